// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/similarity_panel.h"

#include <wx/sizer.h>

#include <algorithm>
#include <cmath>

namespace coopmap::viewer {
namespace {
const char* const kStageNames[] = {"excluded",
                                   "dropped by P_av",
                                   "dropped by direction",
                                   "dropped by P_dv",
                                   "rejected by ICP",
                                   "accepted"};
const char* const kColumns[] = {
    "A", "B", "P_av", "P_dv", "ICP score", "submap", "matched", "accepted"};

wxString num(double v, const char* fmt = "%.3f") {
    return std::isfinite(v) ? wxString::Format(fmt, v) : wxString("-");
}
float at(const Eigen::MatrixXf& m, int r, int c) {
    return r >= 0 && c >= 0 && r < m.rows() && c < m.cols() ? m(r, c) : std::nanf("");
}
}  // namespace

SimilarityPanel::SimilarityPanel(wxWindow* parent)
    : wxPanel(parent, wxID_ANY, wxDefaultPosition, wxDefaultSize, wxTAB_TRAVERSAL, "similarity") {
    auto* top = new wxBoxSizer(wxVERTICAL);
    auto* maps = new wxBoxSizer(wxHORIZONTAL);
    pav_ = new HeatmapPanel(this, "heatmap_pav", "attribute similarity P_av", -1.f, 1.f);
    pdv_ = new HeatmapPanel(this, "heatmap_pdv", "distribution similarity P_dv", 0.f, 1.f);
    maps->Add(pav_, 1, wxEXPAND | wxALL, 2);
    maps->Add(pdv_, 1, wxEXPAND | wxALL, 2);
    top->Add(maps, 3, wxEXPAND);
    funnel_ = new wxStaticText(
        this, wxID_ANY, "funnel: -", wxDefaultPosition, wxDefaultSize, 0, "funnel");
    top->Add(funnel_, 0, wxALL, 3);
    list_ = new wxListCtrl(this,
                           wxID_ANY,
                           wxDefaultPosition,
                           wxSize(-1, 120),
                           wxLC_REPORT | wxLC_SINGLE_SEL,
                           wxDefaultValidator,
                           "candidates");
    for (int c = 0; c < 8; ++c)
        list_->AppendColumn(kColumns[c], wxLIST_FORMAT_LEFT, c < 2 ? 40 : 70);
    top->Add(list_, 2, wxEXPAND | wxALL, 2);
    SetSizer(top);

    const auto clicked = [this](int r, int c) {
        if (on_select) on_select(r, c);
    };
    const auto hovered = [this](int r, int c) {
        if (on_hover) on_hover(describePair(r, c));
    };
    for (auto* h : {pav_, pdv_}) {
        h->on_click = clicked;
        h->on_hover = hovered;
    }
    list_->Bind(wxEVT_LIST_COL_CLICK, &SimilarityPanel::onColumn, this);
    list_->Bind(wxEVT_LIST_ITEM_SELECTED, [this](wxListEvent& e) {
        if (filling_ || !match_) return;
        const auto& c = match_->candidates[static_cast<std::size_t>(
            order_[static_cast<std::size_t>(e.GetIndex())])];
        if (on_select) on_select(c.a, c.b);
    });
}

wxString SimilarityPanel::describePair(int a, int b) const {
    if (!match_) return {};
    wxString s = wxString::Format("A %d x B %d: P_av %s, P_dv %s",
                                  a,
                                  b,
                                  num(at(match_->P_av, a, b)),
                                  num(at(match_->P_dv, a, b)));
    const float st = at(match_->stage, a, b);
    if (std::isfinite(st) && st >= 0 && st <= 5) s << ", " << kStageNames[static_cast<int>(st)];
    if (const int k = match_->findCandidate(a, b); k >= 0) {
        const auto& c = match_->candidates[static_cast<std::size_t>(k)];
        s << ", ICP score " << num(c.score, "%.4f") << " m^2, submap "
          << num(c.submap_score, "%.4f") << ", matched " << num(c.matched_fraction, "%.2f");
    }
    return s;
}

void SimilarityPanel::setMatch(std::shared_ptr<const MatchSummary> match) {
    match_ = std::move(match);
    pav_->setMatrix(match_->P_av);
    pdv_->setMatrix(match_->P_dv);
    std::vector<std::pair<int, int>> cells;
    for (const auto& c : match_->candidates) cells.emplace_back(c.a, c.b);
    pav_->setSurvivors(cells);
    pdv_->setSurvivors(cells);
    std::optional<std::pair<int, int>> best;
    if (match_->best >= 0) {
        const auto& c = match_->candidates[static_cast<std::size_t>(match_->best)];
        best = std::pair{c.a, c.b};
    }
    pav_->setBest(best);
    pdv_->setBest(best);
    const auto& f = match_->funnel;
    funnel_->SetLabel(wxString::Format(
        "funnel: %zu pairs -> %zu by P_av -> %zu by direction -> %zu by P_dv -> %zu accepted by "
        "ICP%s",
        f.pairs,
        f.attribute,
        f.direction,
        f.distribution,
        f.icp,
        match_->best < 0 ? wxString("  (no overlap: " + match_->no_overlap_reason + ")")
                         : wxString()));
    order_.clear();
    for (std::size_t i = 0; i < match_->candidates.size(); ++i)
        order_.push_back(static_cast<int>(i));
    fillList();
}

void SimilarityPanel::onColumn(wxListEvent& e) {
    const int col = e.GetColumn();
    if (col == sort_column_)
        sort_ascending_ = !sort_ascending_;
    else {
        sort_column_ = col;
        sort_ascending_ = col < 2 || col == 4 || col == 5;  // scores: low first; similarity: high
    }
    fillList();
}

void SimilarityPanel::fillList() {
    if (!match_) return;
    const auto key = [this](int i) -> double {
        const auto& c = match_->candidates[static_cast<std::size_t>(i)];
        const double v[] = {double(c.a),
                            double(c.b),
                            c.p_av,
                            c.p_dv,
                            c.score,
                            c.submap_score,
                            c.matched_fraction,
                            double(c.accepted)};
        const double k = v[std::clamp(sort_column_, 0, 7)];
        return std::isfinite(k) ? k : 1e300;
    };
    std::stable_sort(order_.begin(), order_.end(), [&](int x, int y) {
        return sort_ascending_ ? key(x) < key(y) : key(x) > key(y);
    });
    filling_ = true;
    list_->DeleteAllItems();
    for (std::size_t row = 0; row < order_.size(); ++row) {
        const auto& c = match_->candidates[static_cast<std::size_t>(order_[row])];
        const long i = list_->InsertItem(static_cast<long>(row), wxString::Format("%d", c.a));
        list_->SetItem(i, 1, wxString::Format("%d", c.b));
        list_->SetItem(i, 2, num(c.p_av));
        list_->SetItem(i, 3, num(c.p_dv));
        list_->SetItem(i, 4, num(c.score, "%.4f"));
        list_->SetItem(i, 5, num(c.submap_score, "%.4f"));
        list_->SetItem(i, 6, num(c.matched_fraction, "%.2f"));
        list_->SetItem(i, 7, c.accepted ? "yes" : "no");
        if (order_[row] == match_->best) {
            list_->SetItemBackgroundColour(i, wxColour(255, 225, 120));
            list_->SetItemFont(i, list_->GetFont().Bold());
        }
    }
    filling_ = false;
}

void SimilarityPanel::select(int a, int b) {
    pav_->setSelected(std::pair{a, b});
    pdv_->setSelected(std::pair{a, b});
    if (!match_) return;
    const int k = match_->findCandidate(a, b);
    filling_ = true;
    for (long i = 0; i < list_->GetItemCount(); ++i) {
        const bool sel = k >= 0 && order_[static_cast<std::size_t>(i)] == k;
        list_->SetItemState(i, sel ? wxLIST_STATE_SELECTED : 0, wxLIST_STATE_SELECTED);
        if (sel) list_->EnsureVisible(i);
    }
    filling_ = false;
}

}  // namespace coopmap::viewer
