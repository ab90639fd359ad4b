// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/cloud_canvas.h"

#include <GL/gl.h>
#include <mrpt/opengl/CGridPlaneXY.h>
#include <mrpt/opengl/CPointCloudColoured.h>
#include <mrpt/opengl/CSetOfLines.h>
#include <mrpt/opengl/stock_objects.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace coopmap::viewer {

CloudCanvas::CloudCanvas(wxWindow* parent, const wxString& name)
    : mrpt::gui::CWxGLCanvasBase(parent, wxID_ANY, wxDefaultPosition, wxSize(300, 200), 0, name) {
    setContent({}, {}, true);
}

void CloudCanvas::setContent(const std::vector<CloudLayer>& clouds,
                             const std::vector<PathLayer>& paths,
                             bool fit_camera) {
    auto scene = mrpt::opengl::COpenGLScene::Create();
    scene->getViewport()->setCustomBackgroundColor({0.97f, 0.97f, 0.97f});
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
    points_ = 0;
    for (const auto& c : clouds) {
        auto pc = mrpt::opengl::CPointCloudColoured::Create();
        pc->setPointSize(c.point_size);
        pc->reserve(c.points.size());
        for (const auto& p : c.points) {
            pc->push_back(p.p.x(),
                          p.p.y(),
                          p.p.z(),
                          static_cast<float>(p.rgb[0]) / 255.f,
                          static_cast<float>(p.rgb[1]) / 255.f,
                          static_cast<float>(p.rgb[2]) / 255.f);
        }
        points_ += c.points.size();
        scene->insert(pc);
    }
    for (const auto& path : paths) {
        if (path.vertices.size() < 2) continue;
        auto lines = mrpt::opengl::CSetOfLines::Create();
        lines->setLineWidth(path.width);
        lines->setColor_u8(path.colour[0], path.colour[1], path.colour[2]);
        for (std::size_t i = 0; i + 1 < path.vertices.size(); ++i) {
            const auto& p = path.vertices[i];
            const auto& q = path.vertices[i + 1];
            lines->appendLine(p.x(), p.y(), p.z(), q.x(), q.y(), q.z());
        }
        scene->insert(lines);
    }
    // The camera looks at the 2nd..98th percentile box (a few far outliers must not shrink the
    // view), estimated on at most ~20k points.
    std::array<std::vector<float>, 3> axes;
    for (const auto& c : clouds) {
        const std::size_t step = std::max<std::size_t>(1, points_ / 20000);
        for (std::size_t i = 0; i < c.points.size(); i += step)
            for (int k = 0; k < 3; ++k)
                axes[static_cast<std::size_t>(k)].push_back(c.points[i].p[k]);
    }
    for (int k = 0; k < 3; ++k) {
        auto& v = axes[static_cast<std::size_t>(k)];
        if (v.empty()) continue;
        const auto at = [&](double q) {
            const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
            std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
            return v[i];
        };
        lo[k] = at(0.02);
        hi[k] = at(0.98);
    }
    if (points_ == 0) lo = hi = Eigen::Vector3f::Zero();
    const Eigen::Vector3f centre = 0.5f * (lo + hi);
    const float extent = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 2.f});
    const float g = std::ceil(extent / 2 + 1);
    auto grid = mrpt::opengl::CGridPlaneXY::Create(
        centre.x() - g, centre.x() + g, centre.y() - g, centre.y() + g, lo.z(), 1.f);
    grid->setColor(0.6f, 0.6f, 0.6f, 0.5f);
    scene->insert(grid);
    scene->insert(mrpt::opengl::stock_objects::CornerXYZSimple(1.f, 2.f));
    setOpenGLSceneRef(scene);
    if (fit_camera) {
        setCameraPointing(centre.x(), centre.y(), centre.z());
        setZoomDistance(1.9f * extent);
        setElevationDegrees(55.f);
        setAzimuthDegrees(-90.f);
    }
    Refresh(false);
}

void CloudCanvas::OnPostRender() {
    if (!grab_) return;
    grab_ = false;
    const wxSize sz = GetClientSize();
    const int w = sz.GetWidth(), h = sz.GetHeight();
    if (w <= 0 || h <= 0) return;
    std::vector<unsigned char> buf(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, buf.data());
    // GL rows run bottom to top; wxImage wants top to bottom (and takes ownership via malloc).
    auto* data = static_cast<unsigned char*>(std::malloc(buf.size()));
    const std::size_t row = static_cast<std::size_t>(w) * 3;
    for (int y = 0; y < h; ++y)
        std::copy_n(&buf[static_cast<std::size_t>(h - 1 - y) * row],
                    row,
                    &data[static_cast<std::size_t>(y) * row]);
    grabbed_ = wxImage(w, h, data);
}

wxImage CloudCanvas::grab() {
    grabbed_ = wxImage();
    grab_ = true;
    Refresh(false);
    Update();
    grab_ = false;
    return grabbed_;
}

}  // namespace coopmap::viewer
