// SPDX-License-Identifier: BSD-3-Clause
// The merge review: the two local maps overlaid in the proposed global frame, nudges, the final
// ICP, Accept and Reject.
#pragma once

#include <coopmap/apps/all_params.h>
#include <wx/button.h>
#include <wx/panel.h>
#include <wx/spinctrl.h>
#include <wx/stattext.h>
#include <wx/textctrl.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "coopmap/viewer/cloud_canvas.h"
#include "coopmap/viewer/decision.h"
#include "coopmap/viewer/review_data.h"

namespace coopmap::viewer {

/// What to do when Accept would replace an earlier accepted result.
enum class OverwritePolicy { Ask, Always, Never };

/// Overlay, controls and decision of the merge.
class MergePanel : public wxPanel {
public:
    MergePanel(wxWindow* parent, const apps::AllParams& params);
    ~MergePanel() override;

    /// Where decision.json and the merged outputs go, and the overwrite policy.
    void setOutput(const std::filesystem::path& out_dir, OverwritePolicy policy);
    void setData(std::shared_ptr<const MatchSummary> match,
                 std::shared_ptr<const RobotData> a,
                 std::shared_ptr<const RobotData> b,
                 std::optional<mrpt::poses::CPose3D> T_global_b_from_merge = std::nullopt);
    /// Proposes pair (a, b) (keyframe indices) with its candidate's T_a_b (identity-free: a pair
    /// that is not a candidate starts from the canonical-frame hypothesis of no offset).
    void setPair(int a, int b);

    /// The transform currently proposed (pair's T_a_b, nudged, refined).
    [[nodiscard]] mrpt::poses::CPose2D currentT_a_b() const;
    [[nodiscard]] mrpt::poses::CPose3D currentT_global_b() const;
    [[nodiscard]] std::optional<std::pair<int, int>> pair() const;

    /// Re-runs the final ICP from the nudged transform (point-to-line ICP on the keyframes'
    /// 2D structure points around the pair).
    void refine();
    /// Records an acceptance / a rejection (with the reason box's text) in a background thread;
    /// true if started. on_recorded is called (GUI thread) when it is done.
    bool accept();
    bool reject();
    /// A decision is being written.
    [[nodiscard]] bool busy() const { return busy_; }

    [[nodiscard]] CloudCanvas* canvas() const { return canvas_; }
    [[nodiscard]] wxButton* acceptButton() const { return accept_; }
    [[nodiscard]] wxStaticText* statusText() const { return status_; }

    /// Called with a one-line message after each action.
    std::function<void(const wxString&)> on_message;
    /// Called when a started accept() / reject() has finished.
    std::function<void()> on_recorded;

private:
    void updateOverlay(bool fit_camera);
    void message(const wxString& m);
    bool record(bool accepted);
    void setBusy(bool busy);
    void finishRecord(const Decision& d, const RecordResult& res, const std::string& error);
    [[nodiscard]] mrpt::poses::CPose2D nudgedT() const;

    const apps::AllParams& params_;
    std::filesystem::path out_dir_;
    OverwritePolicy policy_ = OverwritePolicy::Ask;
    std::shared_ptr<const MatchSummary> match_;
    std::shared_ptr<const RobotData> a_, b_;
    std::optional<mrpt::poses::CPose3D> T_global_b_merge_;
    std::optional<std::pair<int, int>> pair_;
    mrpt::poses::CPose2D T_a_b_;  ///< the pair's transform, after the last ICP
    std::optional<double> score_;
    bool refined_ = false;
    bool use_merge_ = false;
    bool busy_ = false;
    std::thread worker_;  ///< showing merge.json's transform (until a pair is picked)
    CloudCanvas* canvas_ = nullptr;
    wxStaticText *pair_text_ = nullptr, *status_ = nullptr;
    wxSpinCtrlDouble *dx_ = nullptr, *dy_ = nullptr, *dyaw_ = nullptr;
    wxTextCtrl* reason_ = nullptr;
    wxButton *refine_ = nullptr, *accept_ = nullptr, *reject_ = nullptr;
};

}  // namespace coopmap::viewer
