// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/heatmap_panel.h"

#include <coopmap/apps/drawing.h>
#include <wx/dcbuffer.h>

#include <algorithm>
#include <cmath>

namespace coopmap::viewer {
namespace {
constexpr int kLeft = 34, kTop = 22, kRight = 64, kBottom = 22;
}

HeatmapPanel::HeatmapPanel(
    wxWindow* parent, const wxString& name, const wxString& title, float lo, float hi)
    : wxPanel(
          parent, wxID_ANY, wxDefaultPosition, wxSize(260, 220), wxFULL_REPAINT_ON_RESIZE, name),
      title_(title),
      lo_(lo),
      hi_(hi) {
    SetBackgroundStyle(wxBG_STYLE_PAINT);
    Bind(wxEVT_PAINT, &HeatmapPanel::onPaint, this);
    Bind(wxEVT_MOTION, &HeatmapPanel::onMouse, this);
    Bind(wxEVT_LEFT_DOWN, &HeatmapPanel::onMouse, this);
}

void HeatmapPanel::setMatrix(const Eigen::MatrixXf& m) {
    m_ = m;
    Refresh();
}
void HeatmapPanel::setSurvivors(std::vector<std::pair<int, int>> cells) {
    survivors_ = std::move(cells);
    Refresh();
}
void HeatmapPanel::setBest(std::optional<std::pair<int, int>> cell) {
    best_ = cell;
    Refresh();
}
void HeatmapPanel::setSelected(std::optional<std::pair<int, int>> cell) {
    selected_ = cell;
    Refresh();
}

HeatmapPanel::Layout HeatmapPanel::layout() const {
    const wxSize sz = GetClientSize();
    Layout l;
    const double w = std::max(10, sz.GetWidth() - kLeft - kRight);
    const double h = std::max(10, sz.GetHeight() - kTop - kBottom);
    const auto rows = static_cast<double>(std::max<Eigen::Index>(1, m_.rows()));
    const auto cols = static_cast<double>(std::max<Eigen::Index>(1, m_.cols()));
    const double cell = std::min(w / cols, h / rows);
    l.cw = l.ch = cell;
    l.x0 = kLeft;
    l.y0 = kTop;
    l.bar_x = static_cast<int>(kLeft + cell * cols + 10);
    return l;
}

std::optional<std::pair<int, int>> HeatmapPanel::cellAt(const wxPoint& p) const {
    if (m_.size() == 0) return std::nullopt;
    const Layout l = layout();
    const int c = static_cast<int>(std::floor((p.x - l.x0) / l.cw));
    const int r = static_cast<int>(std::floor((p.y - l.y0) / l.ch));
    if (r < 0 || c < 0 || r >= m_.rows() || c >= m_.cols()) return std::nullopt;
    return std::pair{r, c};
}

wxPoint HeatmapPanel::cellCentre(int row, int col) const {
    const Layout l = layout();
    return {static_cast<int>(l.x0 + (col + 0.5) * l.cw),
            static_cast<int>(l.y0 + (row + 0.5) * l.ch)};
}

void HeatmapPanel::onMouse(wxMouseEvent& e) {
    const auto cell = cellAt(e.GetPosition());
    if (e.LeftDown()) {
        SetFocus();
        if (cell && on_click) on_click(cell->first, cell->second);
    } else if (cell != hovered_) {
        hovered_ = cell;
        if (cell && on_hover) on_hover(cell->first, cell->second);
    }
    e.Skip();
}

void HeatmapPanel::onPaint(wxPaintEvent&) {
    wxAutoBufferedPaintDC dc(this);
    dc.SetBackground(*wxWHITE_BRUSH);
    dc.Clear();
    dc.SetFont(wxFont(wxFontInfo(8)));
    dc.SetTextForeground(*wxBLACK);
    dc.DrawText(title_, kLeft, 3);
    if (m_.size() == 0) {
        dc.DrawText("(no data)", kLeft, kTop + 10);
        return;
    }
    const Layout l = layout();
    dc.SetPen(*wxTRANSPARENT_PEN);
    const auto px = [](double v) { return static_cast<int>(std::lround(v)); };
    for (Eigen::Index r = 0; r < m_.rows(); ++r)
        for (Eigen::Index c = 0; c < m_.cols(); ++c) {
            const auto rgb = apps::heatmapColour(m_(r, c), lo_, hi_);
            dc.SetBrush(wxBrush(wxColour(rgb[0], rgb[1], rgb[2])));
            const int x = px(l.x0 + static_cast<double>(c) * l.cw),
                      y = px(l.y0 + static_cast<double>(r) * l.ch);
            dc.DrawRectangle(x,
                             y,
                             px(l.x0 + static_cast<double>(c + 1) * l.cw) - x,
                             px(l.y0 + static_cast<double>(r + 1) * l.ch) - y);
        }
    const int ring = std::clamp(px(l.cw / 3), 2, 6);
    dc.SetBrush(*wxTRANSPARENT_BRUSH);
    dc.SetPen(wxPen(*wxWHITE, 1));
    for (const auto& [r, c] : survivors_) dc.DrawCircle(cellCentre(r, c), ring);
    if (best_) {
        dc.SetPen(wxPen(*wxRED, 2));
        dc.DrawCircle(cellCentre(best_->first, best_->second), ring + 4);
    }
    if (selected_) {
        dc.SetPen(wxPen(wxColour(255, 0, 255), 2));
        const wxPoint p = cellCentre(selected_->first, selected_->second);
        const int s = std::max(ring + 6, px(l.cw / 2) + 2);
        dc.DrawRectangle(p.x - s, p.y - s, 2 * s, 2 * s);
    }
    // Axes labels and the colour bar.
    const int H = px(static_cast<double>(m_.rows()) * l.ch);
    const int W = px(static_cast<double>(m_.cols()) * l.cw);
    dc.DrawText(
        wxString::Format("B keyframe (%d) ->", static_cast<int>(m_.cols())), kLeft, kTop + H + 3);
    dc.DrawRotatedText(wxString::Format("A keyframe (%d) ->", static_cast<int>(m_.rows())),
                       4,
                       kTop + std::min(H, 140),
                       90);
    for (int y = 0; y < H; ++y) {
        const float v =
            hi_ - (hi_ - lo_) * static_cast<float>(y) / static_cast<float>(std::max(1, H - 1));
        const auto rgb = apps::heatmapColour(v, lo_, hi_);
        dc.SetPen(wxPen(wxColour(rgb[0], rgb[1], rgb[2])));
        dc.DrawLine(l.bar_x, kTop + y, l.bar_x + 14, kTop + y);
    }
    dc.DrawText(wxString::Format("%.2f", static_cast<double>(hi_)), l.bar_x + 17, kTop - 4);
    dc.DrawText(wxString::Format("%.2f", static_cast<double>(lo_)), l.bar_x + 17, kTop + H - 10);
    (void)W;
}

}  // namespace coopmap::viewer
