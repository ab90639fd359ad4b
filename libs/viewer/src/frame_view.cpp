// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/frame_view.h"

#include <wx/dcbuffer.h>
#include <wx/sizer.h>

#include <algorithm>

namespace coopmap::viewer {

ImagePanel::ImagePanel(wxWindow* parent, const wxString& name)
    : wxPanel(
          parent, wxID_ANY, wxDefaultPosition, wxSize(240, 200), wxFULL_REPAINT_ON_RESIZE, name) {
    SetBackgroundStyle(wxBG_STYLE_PAINT);
    Bind(wxEVT_PAINT, &ImagePanel::onPaint, this);
}

void ImagePanel::setImage(const wxImage& image) {
    image_ = image;
    Refresh();
}

void ImagePanel::onPaint(wxPaintEvent&) {
    wxAutoBufferedPaintDC dc(this);
    dc.SetBackground(*wxWHITE_BRUSH);
    dc.Clear();
    if (!image_.IsOk()) return;
    const wxSize sz = GetClientSize();
    const double s = std::min(static_cast<double>(sz.GetWidth()) / image_.GetWidth(),
                              static_cast<double>(sz.GetHeight()) / image_.GetHeight());
    const int w = std::max(1, static_cast<int>(image_.GetWidth() * s));
    const int h = std::max(1, static_cast<int>(image_.GetHeight() * s));
    dc.DrawBitmap(wxBitmap(image_.Scale(w, h, wxIMAGE_QUALITY_BILINEAR)),
                  (sz.GetWidth() - w) / 2,
                  (sz.GetHeight() - h) / 2);
}

FrameView::FrameView(wxWindow* parent, const wxString& robot_label, const apps::AllParams& params)
    : wxPanel(parent,
              wxID_ANY,
              wxDefaultPosition,
              wxDefaultSize,
              wxTAB_TRAVERSAL,
              "frame_view_" + robot_label),
      label_(robot_label),
      params_(params) {
    auto* top = new wxBoxSizer(wxVERTICAL);
    title_ = new wxStaticText(this, wxID_ANY, "robot " + robot_label + ": loading...");
    title_->SetFont(title_->GetFont().Bold());
    top->Add(title_, 0, wxALL, 3);
    auto* row = new wxBoxSizer(wxHORIZONTAL);
    prev_ = new wxButton(this,
                         wxID_ANY,
                         "<",
                         wxDefaultPosition,
                         wxSize(44, -1),
                         0,
                         wxDefaultValidator,
                         "prev_" + robot_label);
    slider_ = new wxSlider(this,
                           wxID_ANY,
                           0,
                           0,
                           1,
                           wxDefaultPosition,
                           wxDefaultSize,
                           wxSL_HORIZONTAL | wxSL_LABELS,
                           wxDefaultValidator,
                           "slider_" + robot_label);
    next_ = new wxButton(this,
                         wxID_ANY,
                         ">",
                         wxDefaultPosition,
                         wxSize(44, -1),
                         0,
                         wxDefaultValidator,
                         "next_" + robot_label);
    row->Add(prev_, 0, wxALIGN_CENTER_VERTICAL);
    row->Add(slider_, 1, wxEXPAND);
    row->Add(next_, 0, wxALIGN_CENTER_VERTICAL);
    top->Add(row, 0, wxEXPAND | wxLEFT | wxRIGHT, 3);
    auto* views = new wxBoxSizer(wxHORIZONTAL);
    canvas_ = new CloudCanvas(this, "cloud_" + robot_label);
    features_ = new ImagePanel(this, "features_" + robot_label);
    views->Add(canvas_, 1, wxEXPAND | wxALL, 2);
    views->Add(features_, 1, wxEXPAND | wxALL, 2);
    top->Add(views, 1, wxEXPAND);
    SetSizer(top);
    slider_->Enable(false);

    slider_->Bind(wxEVT_SLIDER, [this](wxCommandEvent&) { showPosition(slider_->GetValue()); });
    prev_->Bind(wxEVT_BUTTON, [this](wxCommandEvent&) { showPosition(position_ - 1); });
    next_->Bind(wxEVT_BUTTON, [this](wxCommandEvent&) { showPosition(position_ + 1); });
    // Arrow keys step the keyframe wherever the focus is inside this panel.
    canvas_->Bind(wxEVT_KEY_DOWN, &FrameView::onKey, this);
    features_->Bind(wxEVT_KEY_DOWN, &FrameView::onKey, this);
}

void FrameView::onKey(wxKeyEvent& e) {
    if (e.GetKeyCode() == WXK_LEFT)
        showPosition(position_ - 1);
    else if (e.GetKeyCode() == WXK_RIGHT)
        showPosition(position_ + 1);
    else
        e.Skip();
}

void FrameView::setRobot(std::shared_ptr<const RobotData> robot) {
    robot_ = std::move(robot);
    position_ = -1;
    const int n = robot_ ? static_cast<int>(robot_->keyframes.size()) : 0;
    slider_->SetRange(0, std::max(1, n - 1));
    slider_->Enable(n > 1);
    if (n > 0) showPosition(0);
}

void FrameView::showPosition(int position) {
    if (!robot_ || robot_->keyframes.empty()) return;
    position = std::clamp(position, 0, static_cast<int>(robot_->keyframes.size()) - 1);
    if (slider_->GetValue() != position) slider_->SetValue(position);
    if (position == position_) return;
    position_ = position;
    const auto& kf = robot_->keyframes[static_cast<std::size_t>(position)];
    analysis_ = std::make_unique<FrameAnalysis>(analyzeKeyframe(kf, params_));
    const auto& f = analysis_->features;
    wxString g;
    for (std::size_t t = 0; t < f.G.size(); ++t) g << (t ? " " : "") << f.G[t];
    title_->SetLabel(wxString::Format("robot %s: %s  keyframe %d (frame %d, t = %.2f s)  G = [%s]",
                                      label_,
                                      robot_->name,
                                      kf.index,
                                      kf.frame_index,
                                      kf.timestamp,
                                      g));
    canvas_->setContent({CloudLayer{keyframeCloud(kf), kf.is3D() ? 2.f : 4.f}}, {}, true);
    const auto img = drawFrameAnalysis(kf, *analysis_, params_, 600);
    wxImage wimg(img.width, img.height);
    std::copy(img.rgb.begin(), img.rgb.end(), wimg.GetData());
    features_->setImage(wimg);
    if (on_change) on_change(position_);
}

}  // namespace coopmap::viewer
