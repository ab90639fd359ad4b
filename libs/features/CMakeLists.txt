# SPDX-License-Identifier: BSD-3-Clause
coopmap_add_library(features PUBLIC_DEPS coopmap::core PRIVATE_DEPS opencv_core opencv_imgproc)
