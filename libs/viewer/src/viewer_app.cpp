// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/viewer_app.h"

#include <coopmap/apps/all_params.h>
#include <coopmap/core/atomic_file.h>
#include <mrpt/maps/registerAllClasses.h>
#include <mrpt/obs/registerAllClasses.h>
#include <tclap/CmdLine.h>
#include <unistd.h>
#include <wx/app.h>
#include <wx/image.h>
#include <wx/timer.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "coopmap/viewer/main_frame.h"

namespace coopmap::viewer {
namespace fs = std::filesystem;

ViewerOptions parseViewerOptions(const std::vector<std::string>& args) {
    TCLAP::CmdLine cmd(
        "coopmap-viewer: review the keyframes, fitted features and similarity of two robots, and "
        "accept or reject their merge. OUT is a `coopmap match` or `coopmap run` output folder.",
        ' ',
        "",
        true);
    TCLAP::UnlabeledValueArg<std::string> in(
        "OUT", "match or run output folder", false, "", "OUT", cmd);
    TCLAP::ValueArg<std::string> select(
        "", "select", "select keyframe pair A,B", false, "", "A,B", cmd);
    TCLAP::ValueArg<std::string> shot(
        "", "screenshot", "save the window as PNG once loaded", false, "", "FILE.png", cmd);
    TCLAP::SwitchArg exit_("", "exit", "quit once loaded (after --screenshot)", cmd);
    TCLAP::ValueArg<std::string> out(
        "o", "output", "where Accept/Reject write (default OUT/review)", false, "", "DIR", cmd);
    TCLAP::SwitchArg overwrite("", "overwrite", "Accept replaces an earlier accepted merge", cmd);
    TCLAP::SwitchArg no_overwrite(
        "", "no-overwrite", "Accept never replaces an earlier accepted merge (default: ask)", cmd);
    TCLAP::ValueArg<std::string> config(
        "c", "config", "INI file with parameters", false, "", "INI", cmd);
    TCLAP::SwitchArg timing("", "timing", "print first-paint and load times to stderr", cmd);
    std::vector<std::string> a = args;
    cmd.setExceptionHandling(false);
    cmd.parse(a);
    ViewerOptions o;
    if (!in.getValue().empty()) o.input = in.getValue();
    if (select.isSet()) {
        int x = 0, y = 0;
        char extra = 0;
        if (std::sscanf(select.getValue().c_str(), "%d,%d%c", &x, &y, &extra) != 2 || x < 0 ||
            y < 0)
            throw std::invalid_argument("--select wants two keyframe indices A,B, got '" +
                                        select.getValue() + "'");
        o.select = std::pair{x, y};
    }
    if (shot.isSet()) o.screenshot = shot.getValue();
    o.exit = exit_.getValue();
    if (out.isSet()) o.output = out.getValue();
    if (overwrite.getValue() && no_overwrite.getValue())
        throw std::invalid_argument("--overwrite and --no-overwrite exclude each other");
    if (overwrite.getValue()) o.overwrite = true;
    if (no_overwrite.getValue()) o.overwrite = false;
    if (config.isSet()) o.config = config.getValue();
    o.timing = timing.getValue();
    if ((o.screenshot || o.exit || o.select) && !o.input)
        throw std::invalid_argument("--select, --screenshot and --exit need the folder OUT");
    return o;
}

namespace {
int g_exit_code = 0;

/// [s] since this process started (/proc/self/stat's start time against /proc/uptime): includes
/// loading the shared libraries before main. -1 if unknown.
double processAge() {
    std::ifstream stat("/proc/self/stat"), up("/proc/uptime");
    std::string s;
    std::getline(stat, s);
    const auto close = s.rfind(')');
    double uptime = 0;
    if (close == std::string::npos || !(up >> uptime)) return -1;
    std::istringstream rest(s.substr(close + 2));
    std::string field;
    for (int i = 3; i < 22 && rest >> field; ++i) {
    }
    unsigned long long start = 0;
    if (!(rest >> start)) return -1;
    return uptime - static_cast<double>(start) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

class ViewerApp : public wxApp {
public:
    ViewerApp(ViewerOptions o, apps::AllParams p) : options_(std::move(o)), params_(std::move(p)) {}

    bool OnInit() override {
        wxInitAllImageHandlers();
        age_at_frame_ = processAge();
        frame_ = new MainFrame(params_);
        const OverwritePolicy policy =
            !options_.overwrite   ? (options_.exit ? OverwritePolicy::Never : OverwritePolicy::Ask)
            : *options_.overwrite ? OverwritePolicy::Always
                                  : OverwritePolicy::Never;
        frame_->setOutput(options_.output, policy);
        frame_->on_loaded = [this] { loaded(); };
        frame_->Show();
        if (options_.input) {
            try {
                frame_->openFolder(*options_.input);
            } catch (const std::exception& e) {
                std::cerr << "coopmap-viewer: error: " << e.what() << '\n';
                g_exit_code = 1;
                frame_->Destroy();
                return false;
            }
        }
        return true;
    }

private:
    void loaded() {
        if (options_.timing)
            std::cerr << "coopmap-viewer: window created " << age_at_frame_
                      << " s after the process started; first paint " << frame_->firstPaintSeconds()
                      << " s and local maps loaded " << frame_->loadedSeconds()
                      << " s after that (first paint "
                      << age_at_frame_ + frame_->firstPaintSeconds() << " s, loaded "
                      << age_at_frame_ + frame_->loadedSeconds() << " s after the start)\n";
        if (!frame_->loadError().empty()) {
            std::cerr << "coopmap-viewer: error: " << frame_->loadError() << '\n';
            g_exit_code = 1;
            if (options_.exit || options_.screenshot) frame_->Close(true);
            return;
        }
        if (options_.select) {
            const auto [a, b] = *options_.select;
            if (!frame_->hasKeyframes(a, b)) {
                std::cerr << "coopmap-viewer: --select " << a << ',' << b
                          << ": no such keyframe pair in the local maps\n";
                g_exit_code = 2;
                if (options_.exit || options_.screenshot) frame_->Close(true);
                return;
            }
            frame_->selectPair(a, b);
        }
        if (!options_.screenshot && !options_.exit) return;
        // Give the window a moment to lay out and paint everything before the capture.
        timer_.Bind(wxEVT_TIMER, [this](wxTimerEvent&) { finish(); });
        timer_.StartOnce(700);
    }

    void finish() {
        if (options_.screenshot) {
            const wxImage img = frame_->capture();
            try {
                core::writeFileAtomically(*options_.screenshot, [&](const fs::path& tmp) {
                    if (!img.IsOk() || !img.SaveFile(tmp.string(), wxBITMAP_TYPE_PNG))
                        throw std::runtime_error(options_.screenshot->string() +
                                                 ": cannot write the screenshot");
                });
            } catch (const std::exception& e) {
                std::cerr << "coopmap-viewer: error: " << e.what() << '\n';
                g_exit_code = 1;
            }
        }
        if (options_.exit) frame_->Close(true);
    }

    ViewerOptions options_;
    apps::AllParams params_;
    MainFrame* frame_ = nullptr;
    wxTimer timer_;
    double age_at_frame_ = 0;
};
}  // namespace

int runViewer(int argc, char** argv) {
    ViewerOptions o;
    apps::AllParams params;
    try {
        o = parseViewerOptions(std::vector<std::string>(argv, argv + argc));
    } catch (const TCLAP::ExitException& e) {
        return e.getExitStatus();
    } catch (const TCLAP::ArgException& e) {
        std::cerr << "coopmap-viewer: " << e.error() << " (" << e.argId() << ")\n";
        return 2;
    } catch (const std::invalid_argument& e) {
        std::cerr << "coopmap-viewer: " << e.what() << '\n';
        return 2;
    }
    try {
        if (o.config) params.loadFromFile(*o.config);
    } catch (const std::exception& e) {
        std::cerr << "coopmap-viewer: error: " << e.what() << '\n';
        return 1;
    }
    mrpt::maps::registerAllClasses_mrpt_maps();
    mrpt::obs::registerAllClasses_mrpt_obs();
    g_exit_code = 0;
    wxApp::SetInstance(new ViewerApp(o, params));
    int wx_argc = 1;
    char* wx_argv[] = {argv[0], nullptr};
    const int rc = wxEntry(wx_argc, wx_argv);
    return g_exit_code != 0 ? g_exit_code : rc;
}

}  // namespace coopmap::viewer
