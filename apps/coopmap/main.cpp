// SPDX-License-Identifier: BSD-3-Clause
// coopmap: the command-line program. All logic is in libs/apps (coopmap::apps).
#include <coopmap/apps/cli.h>

int main(int argc, char** argv) { return coopmap::apps::runCoopmap(argc, argv); }
