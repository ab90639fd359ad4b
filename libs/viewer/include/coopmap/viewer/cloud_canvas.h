// SPDX-License-Identifier: BSD-3-Clause
// A 3D view of coloured point clouds and poly-lines (MRPT's wx OpenGL canvas).
#pragma once

#include <coopmap/apps/drawing.h>
#include <coopmap/io/ply.h>
#include <mrpt/gui/CWxGLCanvasBase.h>
#include <wx/image.h>

#include <Eigen/Core>
#include <vector>

namespace coopmap::viewer {

/// One cloud of the view.
struct CloudLayer {
    std::vector<io::ColoredPoint> points;
    float point_size = 2.f;
};

/// A poly-line of the view (trajectories, sensor axes).
struct PathLayer {
    std::vector<Eigen::Vector3f> vertices;
    apps::Rgb colour{0, 0, 0};
    float width = 2.f;
};

/// CWxGLCanvasBase showing CPointCloudColoured layers over a ground grid.
class CloudCanvas : public mrpt::gui::CWxGLCanvasBase {
public:
    CloudCanvas(wxWindow* parent, const wxString& name);

    /// Replaces the scene's content. `fit_camera`: look at the whole content from above.
    void setContent(const std::vector<CloudLayer>& clouds,
                    const std::vector<PathLayer>& paths,
                    bool fit_camera);
    /// Points in the scene (all layers).
    [[nodiscard]] std::size_t pointCount() const { return points_; }

    /// Renders now and returns the canvas's pixels (glReadPixels); an empty image if GL failed.
    [[nodiscard]] wxImage grab();

protected:
    void OnPostRender() override;

private:
    std::size_t points_ = 0;
    bool grab_ = false;
    wxImage grabbed_;
};

}  // namespace coopmap::viewer
