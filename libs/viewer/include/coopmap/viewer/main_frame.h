// SPDX-License-Identifier: BSD-3-Clause
// coopmap-viewer's window: frame review of both robots side by side, similarity, merge.
#pragma once

#include <coopmap/apps/all_params.h>
#include <wx/frame.h>
#include <wx/gauge.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <thread>

#include "coopmap/viewer/frame_view.h"
#include "coopmap/viewer/merge_panel.h"
#include "coopmap/viewer/similarity_panel.h"

namespace coopmap::viewer {

/// The main window.
class MainFrame : public wxFrame {
public:
    explicit MainFrame(const apps::AllParams& params);
    ~MainFrame() override;

    /// Reads the match summary now (shown at once) and loads the local maps in a background
    /// thread (status-bar gauge). Throws naming the folder if it is not a match or run folder.
    void openFolder(const std::filesystem::path& folder);
    /// Where Accept/Reject write (default: <opened folder>/review) and the overwrite policy.
    void setOutput(std::optional<std::filesystem::path> out_dir, OverwritePolicy policy);
    /// Selects pair (a, b): both frame views show it, heatmaps and list mark it, merge uses it.
    void selectPair(int a, int b);
    /// Both robots are loaded and have keyframes a and b.
    [[nodiscard]] bool hasKeyframes(int a, int b) const;

    [[nodiscard]] bool loaded() const { return loaded_; }
    /// Set when the background load failed.
    [[nodiscard]] const std::string& loadError() const { return load_error_; }
    /// Called on the GUI thread when the local maps are loaded (or failed: see loadError()).
    std::function<void()> on_loaded;

    /// The window's pixels, with the GL canvases read back from OpenGL and composited.
    [[nodiscard]] wxImage capture();

    [[nodiscard]] FrameView* frameA() const { return view_a_; }
    [[nodiscard]] FrameView* frameB() const { return view_b_; }
    [[nodiscard]] SimilarityPanel* similarity() const { return similarity_; }
    [[nodiscard]] MergePanel* merge() const { return merge_; }
    [[nodiscard]] std::filesystem::path outputDir() const { return out_dir_; }

    /// Seconds from construction to the first paint and to the end of loading (-1: not yet).
    [[nodiscard]] double firstPaintSeconds() const { return first_paint_; }
    [[nodiscard]] double loadedSeconds() const { return loaded_s_; }

private:
    void onOpen(wxCommandEvent&);
    void onLoaded(std::shared_ptr<const RobotData> a, std::shared_ptr<const RobotData> b);
    void joinLoader();
    [[nodiscard]] double elapsed() const;

    const apps::AllParams& params_;
    std::chrono::steady_clock::time_point t0_;
    double first_paint_ = -1, loaded_s_ = -1;
    ReviewInput input_;
    std::shared_ptr<const MatchSummary> match_;
    std::shared_ptr<const RobotData> robot_a_, robot_b_;
    std::optional<MergeSummary> merge_summary_;
    std::optional<std::filesystem::path> out_override_;
    std::filesystem::path out_dir_;
    OverwritePolicy policy_ = OverwritePolicy::Ask;
    std::thread loader_;
    std::atomic<bool> cancel_{false};
    bool loaded_ = false;
    std::string load_error_;
    FrameView *view_a_ = nullptr, *view_b_ = nullptr;
    SimilarityPanel* similarity_ = nullptr;
    MergePanel* merge_ = nullptr;
    wxGauge* gauge_ = nullptr;
};

}  // namespace coopmap::viewer
