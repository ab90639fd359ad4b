// SPDX-License-Identifier: BSD-3-Clause
// The similarity of the two robots: P_av and P_dv heatmaps, the funnel counts and the sortable
// list of the pairs that reached the ICP stage, the best pair highlighted.
#pragma once

#include <wx/listctrl.h>
#include <wx/panel.h>
#include <wx/stattext.h>

#include <functional>
#include <memory>

#include "coopmap/viewer/heatmap_panel.h"
#include "coopmap/viewer/review_data.h"

namespace coopmap::viewer {

/// Heatmaps, funnel and candidate list of a MatchSummary.
class SimilarityPanel : public wxPanel {
public:
    explicit SimilarityPanel(wxWindow* parent);

    void setMatch(std::shared_ptr<const MatchSummary> match);
    /// Marks pair (a, b) (keyframe indices) on both heatmaps and in the list.
    void select(int a, int b);

    [[nodiscard]] HeatmapPanel* pav() const { return pav_; }
    [[nodiscard]] HeatmapPanel* pdv() const { return pdv_; }
    [[nodiscard]] wxListCtrl* list() const { return list_; }
    /// Text for a pair: indices, P_av, P_dv, stage and (for candidates) the ICP scores.
    [[nodiscard]] wxString describePair(int a, int b) const;

    /// A cell was clicked or a list row chosen.
    std::function<void(int a, int b)> on_select;
    /// The mouse is over a cell (for the status bar).
    std::function<void(const wxString&)> on_hover;

private:
    void fillList();
    void onColumn(wxListEvent& e);

    std::shared_ptr<const MatchSummary> match_;
    std::vector<int> order_;  ///< candidate indices in list order
    int sort_column_ = 5;
    bool sort_ascending_ = true;
    bool filling_ = false;
    HeatmapPanel *pav_ = nullptr, *pdv_ = nullptr;
    wxStaticText* funnel_ = nullptr;
    wxListCtrl* list_ = nullptr;
};

}  // namespace coopmap::viewer
