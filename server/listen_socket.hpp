#pragma once
// The listen socket of `granular serve`: exclusive, with room for bursts.
//
// cpp-httplib 0.11 sets SO_REUSEPORT on its listen socket by default, with which a second
// process binds the same port and the kernel splits the connections between the two (two
// `serve` on two databases answered alternately). SO_REUSEADDR alone still allows a restart
// while old connections linger in TIME_WAIT, but never two listeners. Its listen backlog is 5
// (compiled into Debian's libcpp-httplib): a burst of connections overflows it and clients see
// resets, so the backlog is raised after the bind (listen(2) again on a listening socket only
// changes its backlog; the kernel caps it at net.core.somaxconn).
#include <atomic>
#include <memory>
#include <string>

namespace httplib {
class Server;
}

namespace granular::server {

inline constexpr int kListenBacklog = 1024;

class ListenSocket {
 public:
  // Installs the socket options on `server` (before its bind).
  explicit ListenSocket(httplib::Server& server);
  // After a successful bind: the backlog to kListenBacklog. False if the socket is unknown.
  bool widen_backlog() const;
  // Why `host:port` cannot be bound, for the operator: "port 8080 is in use by another process".
  static std::string bind_failure(const std::string& host, int port);

 private:
  std::shared_ptr<std::atomic<int>> socket_ = std::make_shared<std::atomic<int>>(-1);
};

}  // namespace granular::server
