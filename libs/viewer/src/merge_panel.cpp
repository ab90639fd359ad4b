// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/merge_panel.h"

#include <coopmap/io/ply.h>
#include <wx/msgdlg.h>
#include <wx/sizer.h>
#include <wx/utils.h>

#include <cmath>

#include "coopmap/viewer/overlay.h"
#include "coopmap/viewer/refine.h"

namespace coopmap::viewer {
using mrpt::poses::CPose2D;
using mrpt::poses::CPose3D;

namespace {
constexpr double kDeg = M_PI / 180.0;
const apps::Rgb kColourA{40, 110, 220}, kColourB{240, 140, 30};

std::vector<io::ColoredPoint> thinned(const std::vector<io::ColoredPoint>& pts) {
    return pts.size() > 150000 ? io::voxelDownsample(pts, 0.1) : pts;
}

PathLayer trajectoryPath(const core::Trajectory& t, const CPose3D& T, apps::Rgb c) {
    PathLayer p;
    p.colour = c;
    for (const auto& s : t) {
        const CPose3D q = T + s.pose;
        p.vertices.emplace_back(
            static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
    }
    return p;
}
}  // namespace

MergePanel::MergePanel(wxWindow* parent, const apps::AllParams& params)
    : wxPanel(parent, wxID_ANY, wxDefaultPosition, wxDefaultSize, wxTAB_TRAVERSAL, "merge"),
      params_(params) {
    auto* top = new wxBoxSizer(wxVERTICAL);
    pair_text_ = new wxStaticText(this, wxID_ANY, "merge: no pair selected");
    pair_text_->SetFont(pair_text_->GetFont().Bold());
    top->Add(pair_text_, 0, wxALL, 3);
    canvas_ = new CloudCanvas(this, "cloud_merge");
    top->Add(canvas_, 1, wxEXPAND | wxALL, 2);
    auto* nudge = new wxBoxSizer(wxHORIZONTAL);
    const auto spin = [&](const char* label, const char* name, double range, double step) {
        nudge->Add(new wxStaticText(this, wxID_ANY, label), 0, wxALIGN_CENTER_VERTICAL | wxLEFT, 4);
        auto* s = new wxSpinCtrlDouble(this,
                                       wxID_ANY,
                                       "0",
                                       wxDefaultPosition,
                                       wxSize(130, -1),
                                       wxSP_ARROW_KEYS,
                                       -range,
                                       range,
                                       0,
                                       step,
                                       name);
        s->SetDigits(2);
        nudge->Add(s, 0, wxALIGN_CENTER_VERTICAL);
        s->Bind(wxEVT_SPINCTRLDOUBLE, [this](wxSpinDoubleEvent&) { updateOverlay(false); });
        return s;
    };
    dx_ = spin("dx [m]", "nudge_dx", 20, 0.05);
    dy_ = spin("dy [m]", "nudge_dy", 20, 0.05);
    dyaw_ = spin("dyaw [deg]", "nudge_dyaw", 180, 0.5);
    refine_ = new wxButton(this,
                           wxID_ANY,
                           "Re-run ICP",
                           wxDefaultPosition,
                           wxDefaultSize,
                           0,
                           wxDefaultValidator,
                           "refine");
    nudge->Add(refine_, 0, wxLEFT, 6);
    top->Add(nudge, 0, wxALL, 2);
    auto* act = new wxBoxSizer(wxHORIZONTAL);
    accept_ = new wxButton(this,
                           wxID_ANY,
                           "Accept",
                           wxDefaultPosition,
                           wxDefaultSize,
                           0,
                           wxDefaultValidator,
                           "accept");
    reject_ = new wxButton(this,
                           wxID_ANY,
                           "Reject",
                           wxDefaultPosition,
                           wxDefaultSize,
                           0,
                           wxDefaultValidator,
                           "reject");
    reason_ = new wxTextCtrl(
        this, wxID_ANY, "", wxDefaultPosition, wxDefaultSize, 0, wxDefaultValidator, "reason");
    reason_->SetHint("reason (required to reject)");
    act->Add(accept_, 0, wxALL, 2);
    act->Add(reject_, 0, wxALL, 2);
    act->Add(reason_, 1, wxALL | wxEXPAND, 2);
    top->Add(act, 0, wxEXPAND);
    status_ =
        new wxStaticText(this, wxID_ANY, "", wxDefaultPosition, wxDefaultSize, 0, "merge_status");
    top->Add(status_, 0, wxALL, 3);
    SetSizer(top);
    refine_->Bind(wxEVT_BUTTON, [this](wxCommandEvent&) { refine(); });
    accept_->Bind(wxEVT_BUTTON, [this](wxCommandEvent&) { accept(); });
    reject_->Bind(wxEVT_BUTTON, [this](wxCommandEvent&) { reject(); });
    for (auto* b : {refine_, accept_, reject_}) b->Enable(false);
}

void MergePanel::setOutput(const std::filesystem::path& out_dir, OverwritePolicy policy) {
    out_dir_ = out_dir;
    policy_ = policy;
}

void MergePanel::setData(std::shared_ptr<const MatchSummary> match,
                         std::shared_ptr<const RobotData> a,
                         std::shared_ptr<const RobotData> b,
                         std::optional<CPose3D> T_global_b_from_merge) {
    match_ = std::move(match);
    a_ = std::move(a);
    b_ = std::move(b);
    T_global_b_merge_ = T_global_b_from_merge;
    use_merge_ = T_global_b_merge_.has_value();
    if (match_ && match_->best >= 0) {
        const auto& c = match_->candidates[static_cast<std::size_t>(match_->best)];
        setPair(c.a, c.b);
        use_merge_ = T_global_b_merge_.has_value();
        updateOverlay(true);
    }
}

void MergePanel::setPair(int a, int b) {
    if (!a_ || !b_ || a_->positionOf(a) < 0 || b_->positionOf(b) < 0) {
        message(wxString::Format("pair A %d x B %d: keyframe not in the local maps", a, b));
        return;
    }
    pair_ = std::pair{a, b};
    refined_ = false;
    use_merge_ = false;
    score_.reset();
    T_a_b_ = CPose2D();
    if (match_) {
        if (const int k = match_->findCandidate(a, b); k >= 0) {
            const auto& c = match_->candidates[static_cast<std::size_t>(k)];
            T_a_b_ = c.T_a_b;
            if (std::isfinite(c.score)) score_ = c.score;
        }
    }
    dx_->SetValue(0);
    dy_->SetValue(0);
    dyaw_->SetValue(0);
    for (auto* btn : {refine_, accept_, reject_}) btn->Enable(true);
    updateOverlay(true);
}

std::optional<std::pair<int, int>> MergePanel::pair() const { return pair_; }

CPose2D MergePanel::nudgedT() const {
    return nudged(T_a_b_, dx_->GetValue(), dy_->GetValue(), dyaw_->GetValue() * kDeg);
}

CPose2D MergePanel::currentT_a_b() const { return nudgedT(); }

CPose3D MergePanel::currentT_global_b() const {
    if (use_merge_ && T_global_b_merge_) return *T_global_b_merge_;
    if (!pair_ || !a_ || !b_) return {};
    const auto& ka = a_->keyframes[static_cast<std::size_t>(a_->positionOf(pair_->first))];
    const auto& kb = b_->keyframes[static_cast<std::size_t>(b_->positionOf(pair_->second))];
    return mapTransform(ka.T_map_sensor, kb.T_map_sensor, nudgedT());
}

void MergePanel::updateOverlay(bool fit_camera) {
    if (!a_ || !b_) return;
    const CPose3D T = currentT_global_b();
    std::vector<CloudLayer> clouds{
        {transformCloud(withoutGround(thinned(a_->map)), CPose3D(), kColourA), 1.5f},
        {transformCloud(withoutGround(thinned(b_->map)), T, kColourB), 1.5f}};
    std::vector<PathLayer> paths{trajectoryPath(a_->trajectory, CPose3D(), {10, 50, 140}),
                                 trajectoryPath(b_->trajectory, T, {160, 70, 0})};
    canvas_->setContent(clouds, paths, fit_camera);
    if (fit_camera) canvas_->setElevationDegrees(89.f);
    const CPose2D t = nudgedT();
    if (use_merge_)
        pair_text_->SetLabel("merge: merge.json's T_global_robot (pick a pair to review it)");
    else if (pair_)
        pair_text_->SetLabel(wxString::Format(
            "merge: pair A %d x B %d   T_a_b = (%.3f m, %.3f m, %.2f deg)%s%s",
            pair_->first,
            pair_->second,
            t.x(),
            t.y(),
            t.phi() / kDeg,
            score_ ? wxString::Format("  ICP score %.4f m^2", *score_) : wxString(),
            refined_ ? wxString("  (ICP re-run)") : wxString()));
}

void MergePanel::refine() {
    if (!pair_ || !a_ || !b_) return;
    const int ia = a_->positionOf(pair_->first), ib = b_->positionOf(pair_->second);
    const int radius = std::max(0, params_.icp.submap_radius);
    const auto pa = submapPoints2D(*a_, ia, radius, params_);
    const auto pb = submapPoints2D(*b_, ib, radius, params_);
    if (pa.empty() || pb.empty()) {
        message("Re-run ICP: a keyframe has no structure points");
        return;
    }
    const auto r = refineTransform(pa, pb, nudgedT(), params_.icp);
    T_a_b_ = r.T_a_b;
    score_ = r.score;
    refined_ = true;
    dx_->SetValue(0);
    dy_->SetValue(0);
    dyaw_->SetValue(0);
    updateOverlay(false);
    message(wxString::Format("ICP re-run: %d iterations, score %.4f m^2, matched %.0f %%%s",
                             r.icp.iterations,
                             r.score,
                             100 * r.matched_fraction,
                             r.icp.converged ? "" : " (not converged)"));
}

bool MergePanel::accept() { return record(true); }
bool MergePanel::reject() { return record(false); }

bool MergePanel::record(bool accepted) {
    if (!pair_ || !a_ || !b_ || out_dir_.empty() || busy_) return false;
    Decision d;
    d.accepted = accepted;
    d.reason = reason_->GetValue().ToStdString();
    if (!accepted && d.reason.empty()) {
        message("Reject: write the reason first");
        reason_->SetFocus();
        return false;
    }
    d.match_dir = match_ ? match_->dir : std::filesystem::path();
    d.a = pair_->first;
    d.b = pair_->second;
    d.T_a_b = nudgedT();
    d.T_global_b = currentT_global_b();
    d.nudged = dx_->GetValue() != 0 || dy_->GetValue() != 0 || dyaw_->GetValue() != 0;
    d.refined = refined_;
    d.score = d.nudged ? std::nullopt : score_;
    bool overwrite = policy_ == OverwritePolicy::Always;
    if (!overwrite) {
        std::optional<Decision> prev;
        try {
            prev = readDecision(out_dir_);
        } catch (const std::exception& e) {
            message(wxString("cannot read the earlier decision: ") + e.what());
            return false;
        }
        if (prev && prev->accepted) {
            if (policy_ == OverwritePolicy::Ask &&
                wxMessageBox(
                    "An accepted merge is already in " + out_dir_.string() + ". Replace it?",
                    "coopmap-viewer",
                    wxYES_NO | wxNO_DEFAULT | wxICON_QUESTION,
                    this) == wxYES) {
                overwrite = true;
            } else {
                message("not written: an accepted merge is already in " + out_dir_.string());
                return false;
            }
        }
    }
    // The merge (apps::runMerge) takes seconds on 3D maps: run it off the GUI thread.
    setBusy(true);
    message(accepted ? "merging and writing..." : "writing...");
    worker_ = std::thread([this, d, overwrite, a = a_, b = b_, out = out_dir_, p = params_] {
        RecordResult res;
        std::string error;
        try {
            res = recordDecision(out, d, *a, *b, p, overwrite);
        } catch (const std::exception& e) {
            error = e.what();
        }
        CallAfter([this, res, error, d] { finishRecord(d, res, error); });
    });
    return true;
}

void MergePanel::setBusy(bool busy) {
    busy_ = busy;
    for (auto* btn : {refine_, accept_, reject_}) btn->Enable(!busy && pair_.has_value());
}

void MergePanel::finishRecord(const Decision& d,
                              const RecordResult& res,
                              const std::string& error) {
    if (worker_.joinable()) worker_.join();
    setBusy(false);
    if (!error.empty()) {
        message("cannot write the decision: " + error);
    } else if (res.status == RecordStatus::WouldOverwrite) {
        message("not written: an accepted merge is already in " + out_dir_.string());
    } else if (res.merge && !res.merge->joined) {
        message(wxString::Format("accepted pair A %d x B %d, but the merge did not join B: %s (%s)",
                                 d.a,
                                 d.b,
                                 res.merge->reason,
                                 out_dir_.string()));
    } else {
        message(wxString::Format("%s pair A %d x B %d: written to %s",
                                 d.accepted ? "accepted" : "rejected",
                                 d.a,
                                 d.b,
                                 out_dir_.string()));
    }
    if (on_recorded) on_recorded();
}

MergePanel::~MergePanel() {
    if (worker_.joinable()) worker_.join();
}

void MergePanel::message(const wxString& m) {
    status_->SetLabel(m);
    if (on_message) on_message(m);
}

}  // namespace coopmap::viewer
