// SPDX-License-Identifier: BSD-3-Clause
// The real coopmap-viewer window under a (virtual) X server: driven with wxUIActionSimulator,
// and the scripted screenshot of the coopmap-viewer binary. Run by ctest under xvfb-run.
#include <coopmap/viewer/main_frame.h>
#include <gtest/gtest.h>
#include <mrpt/maps/registerAllClasses.h>
#include <mrpt/obs/registerAllClasses.h>
#include <wx/app.h>
#include <wx/evtloop.h>
#include <wx/image.h>
#include <wx/uiaction.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "review_fixture.h"

namespace {
namespace fs = std::filesystem;
using namespace coopmap::viewer;
using Clock = std::chrono::steady_clock;

class WxEnvironment : public testing::Environment {
public:
    void SetUp() override {
        mrpt::maps::registerAllClasses_mrpt_maps();
        mrpt::obs::registerAllClasses_mrpt_obs();
        static int argc = 1;
        static char name[] = "coopmap_viewer_gui_tests";
        static char* argv[] = {name, nullptr};
        wxApp::SetInstance(new wxApp);
        ASSERT_TRUE(wxEntryStart(argc, argv)) << "no X display (run under xvfb-run)";
        wxTheApp->OnInit();
        wxInitAllImageHandlers();
        loop_ = new wxGUIEventLoop;
        wxEventLoopBase::SetActive(loop_);
    }
    void TearDown() override {
        wxTheApp->OnExit();
        wxEntryCleanup();
    }

private:
    wxGUIEventLoop* loop_ = nullptr;
};
const auto* const kEnv = testing::AddGlobalTestEnvironment(new WxEnvironment);

/// Runs the event loop for `seconds`, or until `done` holds.
bool pump(double seconds, const std::function<bool()>& done = {}) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    auto* loop = wxEventLoopBase::GetActive();
    while (Clock::now() < end) {
        while (loop->Pending()) loop->Dispatch();
        wxTheApp->ProcessPendingEvents();
        loop->ProcessIdle();
        if (done && done()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return done ? done() : true;
}

void clickAt(wxWindow* w, const wxPoint& client) {
    wxUIActionSimulator sim;
    sim.MouseMove(w->ClientToScreen(client));
    pump(0.15);
    sim.MouseClick();
    pump(0.3);
}
void clickCentre(wxWindow* w) {
    const wxSize s = w->GetClientSize();
    clickAt(w, wxPoint(s.GetWidth() / 2, s.GetHeight() / 2));
}

nlohmann::json readJson(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

TEST(ViewerWindow, SliderHeatmapClickAndAcceptWriteTheMerge) {
    const auto fixture = test::reviewFixture();
    const auto out = coopmap::test::scratchDir("viewer_gui_accept") / "review";
    coopmap::apps::AllParams params;
    auto* frame = new MainFrame(params);
    frame->SetSize(1580, 960);
    frame->setOutput(out, OverwritePolicy::Never);
    frame->Show();
    frame->Raise();
    frame->openFolder(fixture / "match");
    ASSERT_TRUE(pump(30, [&] { return frame->loaded(); })) << "loading did not finish";
    ASSERT_TRUE(frame->loadError().empty()) << frame->loadError();
    pump(0.5);
    const auto summary = loadMatchSummary(fixture / "match");
    ASSERT_GE(summary.best, 0);

    // The slider: focus it and press the right arrow key; the step button of robot B.
    FrameView* a = frame->frameA();
    FrameView* b = frame->frameB();
    a->showPosition(0);
    pump(0.2);
    clickAt(a->slider(), wxPoint(3, a->slider()->GetClientSize().GetHeight() / 2));
    a->slider()->SetFocus();
    pump(0.2);
    const int before = a->position();
    wxUIActionSimulator sim;
    sim.Char(WXK_RIGHT);
    pump(0.5);
    EXPECT_EQ(a->position(), before + 1) << "the arrow key did not step robot A's keyframe";
    b->showPosition(0);
    pump(0.2);
    clickCentre(wxWindow::FindWindowByName("next_B", frame));
    EXPECT_EQ(b->position(), 1) << "the > button did not step robot B's keyframe";

    // Click a heatmap cell: the pair with the lowest P_av-ranked candidate that is not the best
    // (or the best if it is the only one).
    auto pick = summary.candidates[static_cast<std::size_t>(summary.best)];
    for (const auto& c : summary.candidates)
        if (c.a != pick.a || c.b != pick.b) {
            pick = c;
            break;
        }
    HeatmapPanel* pav = frame->similarity()->pav();
    clickAt(pav, pav->cellCentre(pick.a, pick.b));
    EXPECT_EQ(a->position(), pick.a) << "heatmap click did not show A's keyframe";
    EXPECT_EQ(b->position(), pick.b) << "heatmap click did not show B's keyframe";
    ASSERT_TRUE(frame->merge()->pair());
    EXPECT_EQ(*frame->merge()->pair(), std::make_pair(pick.a, pick.b));
    EXPECT_GT(frame->merge()->canvas()->pointCount(), 0u);

    // Go back to the best pair and accept it.
    const auto& best = summary.candidates[static_cast<std::size_t>(summary.best)];
    clickAt(pav, pav->cellCentre(best.a, best.b));
    ASSERT_EQ(*frame->merge()->pair(), std::make_pair(best.a, best.b));
    clickCentre(frame->merge()->acceptButton());
    ASSERT_TRUE(pump(60, [&] { return !frame->merge()->busy(); }));
    ASSERT_TRUE(fs::exists(out / "decision.json")) << "Accept wrote no decision";
    const auto d = readJson(out / "decision.json");
    EXPECT_TRUE(d["accepted"].get<bool>());
    EXPECT_EQ(d["pair"]["a"].get<int>(), best.a);
    EXPECT_EQ(d["pair"]["b"].get<int>(), best.b);
    EXPECT_NEAR(d["T_a_b"]["x"].get<double>(), best.T_a_b.x(), 1e-9);
    EXPECT_FALSE(d["time"].get<std::string>().empty());
    for (const char* f :
         {"merge.json", "global_map.ply", "robot_0.global.tum", "robot_1.global.tum"})
        EXPECT_TRUE(fs::exists(out / f)) << f;
    // The merge placed robot B (merge.json, written by apps::runMerge from the accepted pair).
    const auto m = readJson(out / "merge.json");
    ASSERT_EQ(m["robots"].size(), 2u);
    EXPECT_TRUE(m["robots"][1]["connected"].get<bool>());
    EXPECT_TRUE(d["merge"]["joined"].get<bool>());

    // A second Accept of another pair must not replace the accepted result (policy Never).
    clickAt(pav, pav->cellCentre(pick.a, pick.b));
    clickCentre(frame->merge()->acceptButton());
    ASSERT_TRUE(pump(60, [&] { return !frame->merge()->busy(); }));
    EXPECT_EQ(readJson(out / "decision.json")["pair"]["a"].get<int>(), best.a);
    EXPECT_NE(frame->merge()->statusText()->GetLabel().Find("not written"), wxNOT_FOUND);
    frame->Destroy();
    pump(0.2);
}

/// Share of pixels in a rectangle (fractions of the image) that differ from its commonest
/// colour by more than 40 in some channel.
double contentShare(const wxImage& img, double x0, double y0, double x1, double y1) {
    const int X0 = static_cast<int>(x0 * img.GetWidth()),
              X1 = static_cast<int>(x1 * img.GetWidth());
    const int Y0 = static_cast<int>(y0 * img.GetHeight()),
              Y1 = static_cast<int>(y1 * img.GetHeight());
    std::map<std::uint32_t, int> counts;
    for (int y = Y0; y < Y1; ++y)
        for (int x = X0; x < X1; ++x)
            ++counts[(std::uint32_t(img.GetRed(x, y)) << 16) | (img.GetGreen(x, y) << 8) |
                     img.GetBlue(x, y)];
    std::uint32_t bg = 0;
    int most = -1;
    for (const auto& [c, n] : counts)
        if (n > most) {
            most = n;
            bg = c;
        }
    const int br = int(bg >> 16), bgr = int((bg >> 8) & 255), bb = int(bg & 255);
    int differ = 0;
    for (int y = Y0; y < Y1; ++y)
        for (int x = X0; x < X1; ++x)
            differ += std::abs(img.GetRed(x, y) - br) > 40 ||
                      std::abs(img.GetGreen(x, y) - bgr) > 40 ||
                      std::abs(img.GetBlue(x, y) - bb) > 40;
    return static_cast<double>(differ) / std::max(1, (X1 - X0) * (Y1 - Y0));
}

TEST(ViewerScripted, ScreenshotShowsTheCloudAndTheHeatmaps) {
    const auto fixture = test::reviewFixture();
    const auto dir = coopmap::test::scratchDir("viewer_gui_shot");
    const auto summary = loadMatchSummary(fixture / "match");
    ASSERT_GE(summary.best, 0);
    const auto& best = summary.candidates[static_cast<std::size_t>(summary.best)];
    const char* bin = std::getenv("COOPMAP_BIN_DIR");
    ASSERT_NE(bin, nullptr);
    const std::string cmd = std::string(bin) + "/coopmap-viewer " + (fixture / "match").string() +
                            " --select " + std::to_string(best.a) + "," + std::to_string(best.b) +
                            " --screenshot " + (dir / "shot.png").string() + " --exit -o " +
                            (dir / "review").string() + " 2>" + (dir / "err.txt").string();
    const int rc = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(rc));
    ASSERT_EQ(WEXITSTATUS(rc), 0) << cmd;
    wxImage img;
    ASSERT_TRUE(img.LoadFile((dir / "shot.png").string(), wxBITMAP_TYPE_PNG));
    EXPECT_GT(img.GetWidth(), 1000);
    EXPECT_GT(img.GetHeight(), 700);
    // Layout: frame views on top (3D view left in each half), similarity bottom left, merge
    // bottom right.
    EXPECT_GT(contentShare(img, 0.02, 0.15, 0.22, 0.42), 0.01) << "robot A's 3D view is blank";
    EXPECT_GT(contentShare(img, 0.52, 0.15, 0.72, 0.42), 0.01) << "robot B's 3D view is blank";
    EXPECT_GT(contentShare(img, 0.03, 0.55, 0.16, 0.72), 0.3) << "the P_av heatmap is blank";
    EXPECT_GT(contentShare(img, 0.28, 0.55, 0.41, 0.72), 0.3) << "the P_dv heatmap is blank";
    EXPECT_GT(contentShare(img, 0.55, 0.55, 0.95, 0.85), 0.01) << "the merge view is blank";
    // Scripted mode writes no decision.
    EXPECT_FALSE(fs::exists(dir / "review" / "decision.json"));
}

TEST(ViewerScripted, BadFolderFailsNamingIt) {
    const auto dir = coopmap::test::scratchDir("viewer_gui_bad");
    const char* bin = std::getenv("COOPMAP_BIN_DIR");
    ASSERT_NE(bin, nullptr);
    const std::string cmd = std::string(bin) + "/coopmap-viewer " + (dir / "nothing").string() +
                            " --exit 2>" + (dir / "err.txt").string();
    const int rc = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(rc));
    EXPECT_EQ(WEXITSTATUS(rc), 1);
    std::ifstream in(dir / "err.txt");
    const std::string err((std::istreambuf_iterator<char>(in)), {});
    EXPECT_NE(err.find("nothing"), std::string::npos) << err;
    const std::string bad = std::string(bin) + "/coopmap-viewer --select 1 x 2>/dev/null";
    const int rc2 = std::system(bad.c_str());
    EXPECT_EQ(WEXITSTATUS(rc2), 2);
    // A pair that is not in the local maps.
    const std::string none = std::string(bin) + "/coopmap-viewer " +
                             (test::reviewFixture() / "match").string() +
                             " --select 999,0 --exit 2>" + (dir / "err2.txt").string();
    const int rc3 = std::system(none.c_str());
    EXPECT_EQ(WEXITSTATUS(rc3), 2);
    std::ifstream in2(dir / "err2.txt");
    const std::string err2((std::istreambuf_iterator<char>(in2)), {});
    EXPECT_NE(err2.find("999,0"), std::string::npos) << err2;
}

}  // namespace
