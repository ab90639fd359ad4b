// SPDX-License-Identifier: BSD-3-Clause
// Frame review of one robot: a keyframe slider with step buttons (and the arrow keys), the 3D
// view of the keyframe's cloud and the 2D view of its fitted features.
#pragma once

#include <coopmap/apps/all_params.h>
#include <wx/button.h>
#include <wx/panel.h>
#include <wx/slider.h>
#include <wx/stattext.h>

#include <functional>
#include <memory>

#include "coopmap/viewer/cloud_canvas.h"
#include "coopmap/viewer/frame_analysis.h"
#include "coopmap/viewer/review_data.h"

namespace coopmap::viewer {

/// Shows a wxImage scaled to fit, keeping its aspect ratio.
class ImagePanel : public wxPanel {
public:
    ImagePanel(wxWindow* parent, const wxString& name);
    void setImage(const wxImage& image);
    [[nodiscard]] bool hasImage() const { return image_.IsOk(); }

private:
    void onPaint(wxPaintEvent&);
    wxImage image_;
};

/// The frame review of one robot ("A" or "B").
class FrameView : public wxPanel {
public:
    FrameView(wxWindow* parent, const wxString& robot_label, const apps::AllParams& params);

    void setRobot(std::shared_ptr<const RobotData> robot);
    /// Shows the keyframe at `position` in the robot's sequence (clamped).
    void showPosition(int position);
    [[nodiscard]] int position() const { return position_; }
    [[nodiscard]] const FrameAnalysis* analysis() const { return analysis_.get(); }

    [[nodiscard]] wxSlider* slider() const { return slider_; }
    [[nodiscard]] CloudCanvas* canvas() const { return canvas_; }
    [[nodiscard]] ImagePanel* featuresPanel() const { return features_; }

    /// Called after the shown keyframe changed (position).
    std::function<void(int)> on_change;

private:
    void onKey(wxKeyEvent& e);

    wxString label_;
    const apps::AllParams& params_;
    std::shared_ptr<const RobotData> robot_;
    int position_ = -1;
    std::unique_ptr<FrameAnalysis> analysis_;
    wxStaticText* title_ = nullptr;
    wxSlider* slider_ = nullptr;
    wxButton *prev_ = nullptr, *next_ = nullptr;
    CloudCanvas* canvas_ = nullptr;
    ImagePanel* features_ = nullptr;
};

}  // namespace coopmap::viewer
