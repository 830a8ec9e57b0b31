#include "app/video_encoder.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

extern char** environ;

namespace ph::studio {
namespace {

bool executable(const std::string& p) { return access(p.c_str(), X_OK) == 0; }

// The running encoder's child and files, for SIGINT/SIGTERM (Ctrl+C, kill): the handler kills ffmpeg,
// removes FILE.part and FILE.part.log and then dies of the signal as it would have (only
// async-signal-safe calls: kill, waitpid, unlink, signal, raise). One encoder runs at a time (render, the dialog).
volatile sig_atomic_t g_active = 0;
volatile pid_t g_pid = -1;
char g_part[4096], g_log[4096];

extern "C" void on_stop_signal(int sig) {
  if (g_active) {
    if (g_pid > 0) kill(g_pid, SIGKILL), waitpid(g_pid, nullptr, 0);  // gone before its file is (no rewrite after)
    unlink(g_part);
    unlink(g_log);
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

void watch(pid_t pid, const std::string& part, const std::string& log) {
  if (log.size() >= sizeof g_log) return;  // a path this long is not watched (the files stay on a signal)
  g_active = 0;
  std::snprintf(g_part, sizeof g_part, "%s", part.c_str());
  std::snprintf(g_log, sizeof g_log, "%s", log.c_str());
  g_pid = pid;
  g_active = 1;
  for (const int sig : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // started in the background with the signal ignored: so it stays
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, nullptr);
  }
}

void unwatch() { g_active = 0; }

// The last non-empty line ffmpeg wrote to its log (its error), or "".
std::string last_line(const std::string& log) {
  std::ifstream f(log);
  std::string line, last;
  while (std::getline(f, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

// Whether this ffmpeg has the libx264 encoder (`ffmpeg -encoders` lists it).
bool has_libx264(const std::string& ffmpeg) {
  const std::string cmd = "'" + ffmpeg + "' -hide_banner -encoders 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return false;
  char buf[512];
  bool found = false;
  while (std::fgets(buf, sizeof buf, p))
    if (std::strstr(buf, " libx264 ")) found = true;
  pclose(p);
  return found;
}

std::string muxer_of(const std::string& path) {
  const auto ends = [&](const char* e) {
    const std::size_t n = std::strlen(e);
    return path.size() > n && path.compare(path.size() - n, n, e) == 0;
  };
  if (ends(".mp4")) return "mp4";
  if (ends(".mov")) return "mov";
  if (ends(".mkv")) return "matroska";
  return "";
}

class FfmpegEncoder : public ui::VideoEncoder {
 public:
  FfmpegEncoder(std::string path, std::size_t frame_bytes) : path_(std::move(path)), part_(path_ + ".part"), log_(path_ + ".part.log"), bytes_(frame_bytes) {}
  ~FfmpegEncoder() override { abort(); }

  bool start(const std::string& ffmpeg, const std::vector<std::string>& args, std::string& why) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) return why = std::string("cannot make a pipe to ffmpeg: ") + std::strerror(errno), false;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(ffmpeg.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, ffmpeg.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fds[0]);
    if (rc != 0) {
      close(fds[1]);
      pid_ = -1;
      std::remove(log_.c_str());
      return why = "cannot start " + ffmpeg + ": " + std::strerror(rc), false;
    }
    fd_ = fds[1];
    watch(pid_, part_, log_);
    return true;
  }

  std::string write(const std::uint8_t* rgba) override {
    if (fd_ < 0) return "the encoder is closed";
    std::size_t off = 0;
    while (off < bytes_) {
      const ssize_t n = ::write(fd_, rgba + off, bytes_ - off);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const std::string e = failure("ffmpeg stopped reading frames");
        abort();
        return e;
      }
      off += static_cast<std::size_t>(n);
    }
    return "";
  }

  std::string finish() override {
    if (fd_ < 0 && pid_ < 0) return done_ ? "" : "the encoder is closed";
    close(fd_), fd_ = -1;
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      const std::string e = failure("ffmpeg failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
      cleanup();
      return e;
    }
    unwatch();  // ffmpeg has exited: FILE.part is renamed now, no longer removed on a signal
    if (std::rename(part_.c_str(), path_.c_str()) != 0) {
      const std::string e = "cannot rename " + part_ + " to " + path_ + ": " + std::strerror(errno);
      cleanup();
      return e;
    }
    std::remove(log_.c_str());
    done_ = true;
    return "";
  }

  void abort() override {
    if (fd_ >= 0) close(fd_), fd_ = -1;
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      while (waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
      }
      pid_ = -1;
    }
    if (!done_) cleanup();
  }

 private:
  std::string failure(const std::string& what) const {
    const std::string l = last_line(log_);
    return l.empty() ? what : what + ": " + l;
  }
  void cleanup() {
    unwatch();
    std::remove(part_.c_str());
    std::remove(log_.c_str());
  }
  std::string path_, part_, log_;
  std::size_t bytes_;
  pid_t pid_ = -1;
  int fd_ = -1;
  bool done_ = false;
};

std::string rate_text(double fps) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", fps);
  return b;
}

}  // namespace

std::string check_video_folder(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  struct stat st {};
  if (stat(dir.c_str(), &st) != 0) return "the folder '" + dir + "' does not exist";
  if (!S_ISDIR(st.st_mode)) return "'" + dir + "' is not a folder";
  if (access(dir.c_str(), W_OK | X_OK) != 0) return "the folder '" + dir + "' is not writable";
  return "";
}

std::string find_ffmpeg() {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const std::string p = dir + "/ffmpeg";
    struct stat st {};
    if (stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && executable(p)) return p;
  }
  return "";
}

std::unique_ptr<ui::VideoEncoder> open_ffmpeg(const std::string& path, int width, int height, double fps, std::string& why, std::string* codec) {
  const std::string muxer = muxer_of(path);
  if (muxer.empty()) return why = "the video file must end in .mp4, .mov or .mkv, got '" + path + "'", nullptr;
  if (const std::string e = ui::check_video_size(width, height); !e.empty()) return why = e, nullptr;
  if (const std::string e = check_video_folder(path); !e.empty()) return why = e, nullptr;
  const std::string ffmpeg = find_ffmpeg();
  if (ffmpeg.empty()) return why = "ffmpeg is not installed (no ffmpeg on PATH; Debian's package ffmpeg, which make deps installs)", nullptr;
  signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is a write error (EPIPE), not the studio's end
  const bool x264 = has_libx264(ffmpeg);
  std::vector<std::string> args = {"-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgba",
                                   "-s", std::to_string(width) + "x" + std::to_string(height), "-r", rate_text(fps), "-i", "-", "-an"};
  if (x264) args.insert(args.end(), {"-c:v", "libx264", "-preset", "veryfast", "-crf", "18"});
  else args.insert(args.end(), {"-c:v", "mpeg4", "-q:v", "2"});
  args.insert(args.end(), {"-pix_fmt", "yuv420p"});
  if (muxer != "matroska") args.insert(args.end(), {"-movflags", "+faststart"});
  args.insert(args.end(), {"-f", muxer, path + ".part"});
  auto enc = std::make_unique<FfmpegEncoder>(path, static_cast<std::size_t>(width) * height * 4);
  if (!enc->start(ffmpeg, args, why)) return nullptr;
  if (codec) *codec = x264 ? "libx264" : "mpeg4";
  return enc;
}

}  // namespace ph::studio
