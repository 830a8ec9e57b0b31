// File > Export video (issue 21, the desktop): the dialog, and the export run a few frames per UI frame
// through the platform's encoder (Host::open_video) and frame drawing (Host::draw_video_frame).
#include <imgui.h>

#include <algorithm>
#include <cstdio>

#include "ui/studio_ui.hpp"

namespace ph::ui {
namespace {

void tip(const char* text) { item_tip(text); }  // beside the item, wrapped (ui/plot.hpp), as every panel's

// The export has ended (finished, cancelled, failed): the file finished or the encoder aborted (its
// partial file removed), the run's copy dropped, the outcome posted.
void end_export(StudioApp& app) {
  VideoDialog& d = app.video;
  if (!d.job || d.job->running() || !d.encoder) return;
  if (d.job->state() == VideoExport::State::finished) {
    if (std::string e = d.encoder->finish(); !e.empty()) d.job->fail(e);
  }
  if (d.job->state() != VideoExport::State::finished) d.encoder->abort();
  d.encoder.reset();
  d.run.reset();
  notify(app, d.job->progress_text(), d.job->state() == VideoExport::State::failed ? Severity::error : Severity::info);
}

}  // namespace

std::string start_video_export(StudioApp& app) {
  VideoDialog& d = app.video;
  if (d.job && d.job->running()) return "a video export is running (Cancel it first)";
  if (!app.host.open_video || !app.host.draw_video_frame) return "video export: not in this build (headless: phstudio render SCENE --video FILE.mp4)";
  const Studio& s = app.studio;
  const int n = timeline_size(s);
  if (n == 0) return "video export: the run has no step yet (Play it first: the video shows the run's timeline)";
  const double dt = s.doc.scene.planner.dt, run_end = (n - 1) * dt;
  VideoSchedule sc;
  sc.from = d.from, sc.to = d.to < 0 ? std::max(run_end, d.from) : d.to, sc.fps = d.fps, sc.dt = dt, sc.steps = n;
  if (std::string e = check_video_range(sc.fps, sc.from, sc.to, run_end, false); !e.empty()) return "video export: " + e;
  if (std::string e = check_video_size(d.width, d.height, false); !e.empty()) return "video export: " + e;
  const std::string path = d.path;
  if (path.empty()) return "video export: file: needs a name (.mp4, .mov or .mkv)";
  std::string why;
  std::unique_ptr<VideoEncoder> enc = app.host.open_video(path, d.width, d.height, sc.fps, why);
  if (!enc) return "video export: " + why;
  d.encoder = std::move(enc);
  d.run = std::make_shared<Studio>(s);  // the timeline shared (append-only), the playhead the copy's own
  d.view = app.view;
  d.view.hovered_point.reset(), d.view.osculating_sample.reset();  // the cursor's, not the run's
  d.job = VideoExport(path, sc, d.width, d.height);
  return "";
}

void video_export_frame(StudioApp& app, const std::function<bool()>& over_budget) {
  VideoDialog& d = app.video;
  if (!d.job || !d.job->running() || !d.encoder || !d.run) return;
  const int w = d.job->width(), h = d.job->height();
  for (int k = 0; d.job->running(); ++k) {
    if (k > 0 && (!over_budget || over_budget())) break;
    scrub_to(*d.run, d.job->next_step());
    const std::vector<unsigned char> px = app.host.draw_video_frame(app, *d.run, d.view, w, h);
    if (px.size() != static_cast<std::size_t>(w) * h * 4) {
      d.job->fail("the frame could not be drawn (" + std::to_string(w) + "x" + std::to_string(h) + ")");
      break;
    }
    if (std::string e = d.encoder->write(px.data()); !e.empty()) {
      d.job->fail(e);
      break;
    }
    d.job->frame_done();
  }
  end_export(app);
}

void cancel_video_export(StudioApp& app) {
  if (!app.video.job) return;
  app.video.job->cancel();
  end_export(app);
}

void video_dialog(StudioApp& app) {
  VideoDialog& d = app.video;
  if (!d.open) return;
  const float s = app.host.ui_scale;
  ImGui::SetNextWindowSize(ImVec2(440 * s, 0), ImGuiCond_Appearing);
  if (!ImGui::Begin("Export video", &d.open, ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return;
  }
  const bool running = d.job && d.job->running();
  const int n = timeline_size(app.studio);
  const double run_end = n > 0 ? (n - 1) * app.studio.doc.scene.planner.dt : 0.0;
  ImGui::BeginDisabled(running);
  ImGui::PushItemWidth(300 * s);
  ImGui::InputText("file", d.path, sizeof d.path);
  record_item_rect("file");
  tip("Where the video goes: .mp4 (H.264), .mov or .mkv; written as FILE.part and renamed once ffmpeg has finished");
  ImGui::InputDouble("fps", &d.fps, 0, 0, "%.6g");
  record_item_rect("fps");
  tip("Frames per simulated second (0.01 <= fps <= 240): frame k shows t = from + k / fps, the last timeline step at or before it");
  ImGui::InputDouble("from (s)", &d.from, 0, 0, "%.6g");
  ImGui::InputDouble("to (s)", &d.to, 0, 0, "%.6g");
  tip("The range in simulated seconds; to < 0: the run's last step (its verdict when it has ended)");
  ImGui::InputInt("width", &d.width, 0);
  ImGui::InputInt("height", &d.height, 0);
  tip("The video's size in pixels, both even (yuv420p); the 3D view alone, with the view's camera and overlays");
  ImGui::PopItemWidth();
  ImGui::TextWrapped("The run: %d steps, t = 0 to %.2f s. The video shows the 3D view with this camera and these overlays.", n, run_end);
  const bool start = ImGui::Button("Start");
  record_item_rect("Start");
  if (start) {
    d.error = start_video_export(app);
    if (!d.error.empty()) notify(app, d.error, Severity::error);
  }
  ImGui::EndDisabled();
  if (running) {
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) cancel_video_export(app);
    record_item_rect("Cancel");
  }
  if (d.job) {
    const std::string text = d.job->progress_text();
    ImGui::ProgressBar(static_cast<float>(d.job->fraction()), ImVec2(-1, 0), running ? text.c_str() : nullptr);
    if (!running) ImGui::TextWrapped("%s", text.c_str());
  }
  if (!d.error.empty() && !running) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.4f, 1), "%s", d.error.c_str());
  ImGui::End();
}

}  // namespace ph::ui
