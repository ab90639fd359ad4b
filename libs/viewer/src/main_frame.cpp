// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/main_frame.h"

#include <wx/dcclient.h>
#include <wx/dcmemory.h>
#include <wx/dirdlg.h>
#include <wx/menu.h>
#include <wx/msgdlg.h>
#include <wx/sizer.h>
#include <wx/splitter.h>
#include <wx/statusbr.h>

namespace coopmap::viewer {
namespace fs = std::filesystem;

namespace {
struct Cancelled {};
}  // namespace

MainFrame::MainFrame(const apps::AllParams& params)
    : wxFrame(nullptr,
              wxID_ANY,
              "coopmap-viewer",
              wxDefaultPosition,
              wxSize(1580, 960),
              wxDEFAULT_FRAME_STYLE,
              "coopmap_viewer"),
      params_(params),
      t0_(std::chrono::steady_clock::now()) {
    auto* file = new wxMenu;
    file->Append(wxID_OPEN, "&Open...\tCtrl+O", "Open a coopmap match or run output folder");
    file->AppendSeparator();
    file->Append(wxID_EXIT, "&Quit\tCtrl+Q");
    auto* bar = new wxMenuBar;
    bar->Append(file, "&File");
    SetMenuBar(bar);
    Bind(wxEVT_MENU, &MainFrame::onOpen, this, wxID_OPEN);
    Bind(
        wxEVT_MENU, [this](wxCommandEvent&) { Close(); }, wxID_EXIT);

    auto* status = CreateStatusBar(2);
    const int widths[] = {-1, 260};
    status->SetStatusWidths(2, widths);
    gauge_ = new wxGauge(status,
                         wxID_ANY,
                         100,
                         wxDefaultPosition,
                         wxDefaultSize,
                         wxGA_HORIZONTAL | wxGA_SMOOTH,
                         wxDefaultValidator,
                         "load_gauge");
    status->Bind(wxEVT_SIZE, [this, status](wxSizeEvent& e) {
        wxRect r;
        status->GetFieldRect(1, r);
        gauge_->SetSize(r.Deflate(2));
        e.Skip();
    });
    gauge_->Hide();
    SetStatusText("File > Open a `coopmap match` or `coopmap run` output folder");

    auto* root = new wxPanel(this);
    auto* top = new wxBoxSizer(wxVERTICAL);
    auto* frames = new wxBoxSizer(wxHORIZONTAL);
    view_a_ = new FrameView(root, "A", params_);
    view_b_ = new FrameView(root, "B", params_);
    frames->Add(view_a_, 1, wxEXPAND | wxALL, 2);
    frames->Add(view_b_, 1, wxEXPAND | wxALL, 2);
    top->Add(frames, 1, wxEXPAND);
    auto* lower = new wxBoxSizer(wxHORIZONTAL);
    similarity_ = new SimilarityPanel(root);
    merge_ = new MergePanel(root, params_);
    lower->Add(similarity_, 1, wxEXPAND | wxALL, 2);
    lower->Add(merge_, 1, wxEXPAND | wxALL, 2);
    top->Add(lower, 1, wxEXPAND);
    root->SetSizer(top);

    similarity_->on_select = [this](int a, int b) { selectPair(a, b); };
    similarity_->on_hover = [this](const wxString& s) { SetStatusText(s); };
    merge_->on_message = [this](const wxString& s) { SetStatusText(s); };
    Bind(wxEVT_PAINT, [this](wxPaintEvent& e) {
        if (first_paint_ < 0) first_paint_ = elapsed();
        e.Skip();
    });
    root->Bind(wxEVT_PAINT, [this](wxPaintEvent& e) {
        if (first_paint_ < 0) first_paint_ = elapsed();
        e.Skip();
    });
    Bind(wxEVT_CLOSE_WINDOW, [this](wxCloseEvent& e) {
        joinLoader();
        e.Skip();
    });
}

MainFrame::~MainFrame() { joinLoader(); }

double MainFrame::elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void MainFrame::joinLoader() {
    cancel_ = true;
    if (loader_.joinable()) loader_.join();
    cancel_ = false;
}

void MainFrame::setOutput(std::optional<fs::path> out_dir, OverwritePolicy policy) {
    out_override_ = std::move(out_dir);
    policy_ = policy;
    if (out_override_) out_dir_ = *out_override_;
    merge_->setOutput(out_dir_, policy_);
}

void MainFrame::onOpen(wxCommandEvent&) {
    wxDirDialog dlg(this, "Open a coopmap match or run output folder", "", wxDD_DIR_MUST_EXIST);
    if (dlg.ShowModal() != wxID_OK) return;
    try {
        openFolder(dlg.GetPath().ToStdString());
    } catch (const std::exception& e) {
        wxMessageBox(e.what(), "coopmap-viewer: cannot open", wxOK | wxICON_ERROR, this);
    }
}

void MainFrame::openFolder(const fs::path& folder) {
    joinLoader();
    input_ = resolveReviewInput(folder);
    match_ = std::make_shared<const MatchSummary>(loadMatchSummary(input_.match_dir));
    merge_summary_.reset();
    if (input_.merge_json) merge_summary_ = loadMergeSummary(*input_.merge_json);
    if (!out_override_) out_dir_ = input_.root / "review";
    merge_->setOutput(out_dir_, policy_);
    similarity_->setMatch(match_);
    SetTitle("coopmap-viewer: " + input_.root.string());
    loaded_ = false;
    load_error_.clear();
    gauge_->SetValue(0);
    gauge_->Show();
    SetStatusText("loading the local maps of " + match_->localmap_a.filename().string() + " and " +
                  match_->localmap_b.filename().string() + "...");
    const int every = params_.mapping.keyframe_every;
    const fs::path pa = match_->localmap_a, pb = match_->localmap_b;
    loader_ = std::thread([this, every, pa, pb] {
        try {
            std::shared_ptr<const RobotData> robots[2];
            const fs::path dirs[2] = {pa, pb};
            for (int k = 0; k < 2; ++k) {
                robots[k] = std::make_shared<const RobotData>(
                    loadRobot(dirs[k],
                              every,
                              [this, k](std::size_t done, std::size_t total, std::string_view) {
                                  if (cancel_) throw Cancelled{};
                                  const int pct =
                                      total ? static_cast<int>(50 * k + 50 * done / total) : 50 * k;
                                  CallAfter([this, pct] { gauge_->SetValue(std::min(100, pct)); });
                              }));
            }
            CallAfter([this, a = robots[0], b = robots[1]] { onLoaded(a, b); });
        } catch (const Cancelled&) {
        } catch (const std::exception& e) {
            CallAfter([this, msg = std::string(e.what())] {
                load_error_ = msg;
                loaded_ = true;
                gauge_->Hide();
                SetStatusText("cannot load: " + msg);
                if (on_loaded)
                    on_loaded();
                else
                    wxMessageBox(msg, "coopmap-viewer: cannot load", wxOK | wxICON_ERROR, this);
            });
        }
    });
}

void MainFrame::onLoaded(std::shared_ptr<const RobotData> a, std::shared_ptr<const RobotData> b) {
    if (loader_.joinable()) loader_.join();
    robot_a_ = a;
    robot_b_ = b;
    view_a_->setRobot(a);
    view_b_->setRobot(b);
    std::optional<mrpt::poses::CPose3D> T_global_b;
    if (merge_summary_) {
        const auto ia = merge_summary_->T_global_map.find(fs::weakly_canonical(a->dir));
        const auto ib = merge_summary_->T_global_map.find(fs::weakly_canonical(b->dir));
        if (ia != merge_summary_->T_global_map.end() && ib != merge_summary_->T_global_map.end())
            T_global_b = -ia->second + ib->second;  // in A's map frame
    }
    merge_->setData(match_, a, b, T_global_b);
    if (match_->best >= 0) {
        const auto& c = match_->candidates[static_cast<std::size_t>(match_->best)];
        view_a_->showPosition(a->positionOf(c.a));
        view_b_->showPosition(b->positionOf(c.b));
        similarity_->select(c.a, c.b);
    }
    gauge_->Hide();
    loaded_ = true;
    loaded_s_ = elapsed();
    SetStatusText(wxString::Format("loaded %zu + %zu keyframes in %.2f s (first paint at %.2f s)",
                                   a->keyframes.size(),
                                   b->keyframes.size(),
                                   loaded_s_,
                                   first_paint_));
    if (on_loaded) on_loaded();
}

void MainFrame::selectPair(int a, int b) {
    similarity_->select(a, b);
    if (!loaded_ || !load_error_.empty()) return;
    view_a_->showPosition(robot_a_->positionOf(a));
    view_b_->showPosition(robot_b_->positionOf(b));
    merge_->setPair(a, b);
    SetStatusText(similarity_->describePair(a, b));
}

bool MainFrame::hasKeyframes(int a, int b) const {
    return robot_a_ && robot_b_ && robot_a_->positionOf(a) >= 0 && robot_b_->positionOf(b) >= 0;
}

wxImage MainFrame::capture() {
    Raise();
    Update();
    wxClientDC src(this);
    const wxSize sz = GetClientSize();
    wxBitmap bmp(sz.GetWidth(), sz.GetHeight(), 24);
    {
        wxMemoryDC mem(bmp);
        mem.SetBackground(*wxWHITE_BRUSH);
        mem.Clear();
        mem.Blit(0, 0, sz.GetWidth(), sz.GetHeight(), &src, 0, 0);
    }
    wxImage img = bmp.ConvertToImage();
    // GL content is not always in the window DC: paste each canvas's own pixels.
    for (CloudCanvas* c : {view_a_->canvas(), view_b_->canvas(), merge_->canvas()}) {
        const wxImage gl = c->grab();
        if (!gl.IsOk()) continue;
        const wxPoint p = ScreenToClient(c->GetScreenPosition());
        img.Paste(gl, p.x, p.y);
    }
    return img;
}

}  // namespace coopmap::viewer
