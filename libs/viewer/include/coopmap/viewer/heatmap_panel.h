// SPDX-License-Identifier: BSD-3-Clause
// A similarity matrix (rows robot A, columns robot B) drawn as a heatmap with a colour bar;
// hovering and clicking report the cell.
#pragma once

#include <wx/panel.h>

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

namespace coopmap::viewer {

/// Heatmap of a matrix in the colours of apps::heatmapColour.
class HeatmapPanel : public wxPanel {
public:
    HeatmapPanel(wxWindow* parent, const wxString& name, const wxString& title, float lo, float hi);

    void setMatrix(const Eigen::MatrixXf& m);
    /// Cells marked with a small ring (the ICP stage's pairs).
    void setSurvivors(std::vector<std::pair<int, int>> cells);
    void setBest(std::optional<std::pair<int, int>> cell);
    void setSelected(std::optional<std::pair<int, int>> cell);

    /// The cell under a point in client coordinates.
    [[nodiscard]] std::optional<std::pair<int, int>> cellAt(const wxPoint& p) const;
    /// Client coordinates of the centre of cell (row, col).
    [[nodiscard]] wxPoint cellCentre(int row, int col) const;
    [[nodiscard]] const Eigen::MatrixXf& matrix() const { return m_; }

    std::function<void(int row, int col)> on_click;
    std::function<void(int row, int col)> on_hover;

private:
    struct Layout {
        double x0 = 0, y0 = 0, cw = 1, ch = 1;  ///< matrix origin and cell size [px]
        int bar_x = 0;
    };
    [[nodiscard]] Layout layout() const;
    void onPaint(wxPaintEvent&);
    void onMouse(wxMouseEvent&);

    wxString title_;
    float lo_, hi_;
    Eigen::MatrixXf m_;
    std::vector<std::pair<int, int>> survivors_;
    std::optional<std::pair<int, int>> best_, selected_;
    std::optional<std::pair<int, int>> hovered_;
};

}  // namespace coopmap::viewer
