#include "server/subprocess.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <system_error>

extern char** environ;

namespace granular::process {
namespace {

[[noreturn]] void throw_errno(int error, const std::string& what) {
  throw std::system_error(error, std::generic_category(), what);
}

// A file descriptor closed when it goes out of scope.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { reset(); }
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
};

struct Pipe {
  Fd read_end, write_end;
};

Pipe make_pipe() {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw_errno(errno, "pipe2");
  return Pipe{Fd(fds[0]), Fd(fds[1])};
}

void set_non_blocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

std::vector<std::string> child_environment(const Request& request) {
  std::map<std::string, std::string> variables;
  for (char** entry = environ; entry && *entry; ++entry) {
    std::string text = *entry;
    auto eq = text.find('=');
    if (eq != std::string::npos) variables[text.substr(0, eq)] = text.substr(eq + 1);
  }
  for (const auto& [name, value] : request.environment) variables[name] = value;
  std::vector<std::string> result;
  for (const auto& [name, value] : variables) result.push_back(name + "=" + value);
  return result;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> result;
  for (auto& s : strings) result.push_back(s.data());
  result.push_back(nullptr);
  return result;
}

// A write to a pipe whose reader has exited raises SIGPIPE, which would end this process.
// Block it on this thread while we feed the child, and drop one it raised.
class SigpipeBlocked {
 public:
  SigpipeBlocked() {
    sigemptyset(&pipe_only_);
    sigaddset(&pipe_only_, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_only_, &previous_);
  }
  ~SigpipeBlocked() {
    if (!was_pending_) {
      const timespec no_wait{0, 0};
      while (sigtimedwait(&pipe_only_, nullptr, &no_wait) == SIGPIPE) {
      }
    }
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }

 private:
  sigset_t pipe_only_{}, previous_{};
  bool was_pending_ = false;
};

}  // namespace

Result run(const Request& request) {
  if (request.argv.empty()) throw std::invalid_argument("process::run: empty argv");
  Pipe in = make_pipe(), out = make_pipe(), err = make_pipe();

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in.read_end.get(), STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out.write_end.get(), STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err.write_end.get(), STDERR_FILENO);
  std::vector<std::string> arguments = request.argv, environment = child_environment(request);
  std::vector<char*> argv = pointers(arguments), envp = pointers(environment);
  pid_t pid = -1;
  int spawn_error = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_error != 0) throw_errno(spawn_error, "cannot run " + request.argv[0]);
  in.read_end.reset();
  out.write_end.reset();
  err.write_end.reset();

  SigpipeBlocked sigpipe_blocked;
  Result result;
  std::size_t written = 0;
  if (request.standard_input.empty()) in.write_end.reset();
  for (int fd : {in.write_end.get(), out.read_end.get(), err.read_end.get()})
    if (fd >= 0) set_non_blocking(fd);

  const auto deadline = std::chrono::steady_clock::now() + request.timeout;
  while (out.read_end.get() >= 0 || err.read_end.get() >= 0) {
    std::vector<pollfd> watched;
    if (in.write_end.get() >= 0) watched.push_back({in.write_end.get(), POLLOUT, 0});
    if (out.read_end.get() >= 0) watched.push_back({out.read_end.get(), POLLIN, 0});
    if (err.read_end.get() >= 0) watched.push_back({err.read_end.get(), POLLIN, 0});
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      result.timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    int ready = ::poll(watched.data(), watched.size(), static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) throw_errno(errno, "poll");
    for (const pollfd& p : watched) {
      if (p.revents == 0) continue;
      if (p.fd == in.write_end.get()) {
        ssize_t n = ::write(p.fd, request.standard_input.data() + written,
                            request.standard_input.size() - written);
        if (n > 0) written += static_cast<std::size_t>(n);
        // Done, or the child closed its stdin (EPIPE): it has read all it wants.
        if (written == request.standard_input.size() || (n < 0 && errno != EAGAIN && errno != EINTR))
          in.write_end.reset();
        continue;
      }
      char buffer[4096];
      ssize_t n = ::read(p.fd, buffer, sizeof buffer);
      if (n > 0) {
        (p.fd == out.read_end.get() ? result.standard_output : result.standard_error).append(buffer, n);
      } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
        (p.fd == out.read_end.get() ? out : err).read_end.reset();
      }
    }
  }
  in.write_end.reset();

  // The child may outlive its pipes (closed them, or a grandchild holds them no more): wait
  // for it under the same deadline.
  int status = 0;
  for (;;) {
    pid_t done = ::waitpid(pid, &status, result.timed_out ? 0 : WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) throw_errno(errno, "waitpid");
    if (done == 0 && std::chrono::steady_clock::now() >= deadline) {
      result.timed_out = true;
      ::kill(pid, SIGKILL);
    } else if (done == 0) {
      ::usleep(2000);
    }
  }
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  return result;
}

}  // namespace granular::process
