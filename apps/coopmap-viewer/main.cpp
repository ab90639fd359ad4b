// SPDX-License-Identifier: BSD-3-Clause
// coopmap-viewer: the operator's review and approval tool. All logic is in libs/viewer.
#include <coopmap/viewer/viewer_app.h>

int main(int argc, char** argv) { return coopmap::viewer::runViewer(argc, argv); }
