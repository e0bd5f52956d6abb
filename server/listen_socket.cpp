#include "server/listen_socket.hpp"

#include <httplib.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace granular::server {

ListenSocket::ListenSocket(httplib::Server& server) {
  server.set_socket_options([socket = socket_](int descriptor) {
    int yes = 1;
    setsockopt(descriptor, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    // Replacing httplib's socket options also dropped its TCP_NODELAY (set_tcp_nodelay): every
    // keep-alive answer then waited ~40 ms for the client's delayed ACK (Nagle). Accepted
    // connections inherit it from the listening socket.
    setsockopt(descriptor, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
    // httplib tries the host's addresses in turn and keeps the first that binds: the last
    // socket configured is the one that listens.
    socket->store(descriptor);
  });
}

bool ListenSocket::widen_backlog() const {
  const int descriptor = socket_->load();
  int listening = 0;
  socklen_t length = sizeof listening;
  if (descriptor < 0 ||
      getsockopt(descriptor, SOL_SOCKET, SO_ACCEPTCONN, &listening, &length) != 0 || !listening)
    return false;
  return ::listen(descriptor, kListenBacklog) == 0;
}

std::string ListenSocket::bind_failure(const std::string& host, int port) {
  // httplib reports only that the bind failed: bind once more, the same way, to learn why.
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (const int rc = getaddrinfo(host.c_str(), service.c_str(), &hints, &found); rc != 0)
    return "cannot bind " + host + ":" + service + ": " + gai_strerror(rc);
  int error = 0;
  for (addrinfo* address = found; address; address = address->ai_next) {
    const int descriptor = ::socket(address->ai_family, address->ai_socktype, address->ai_protocol);
    if (descriptor < 0) {
      error = errno;
      continue;
    }
    int yes = 1;
    setsockopt(descriptor, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    const bool bound = ::bind(descriptor, address->ai_addr, address->ai_addrlen) == 0;
    error = bound ? 0 : errno;
    ::close(descriptor);
    if (bound || error == EADDRINUSE) break;
  }
  freeaddrinfo(found);
  if (error == EADDRINUSE)
    return "port " + service + " is in use by another process (on " + host + ")";
  if (error == EADDRNOTAVAIL)
    return "cannot bind " + host + ":" + service + ": not an address of this machine";
  if (error == EACCES)
    return "cannot bind " + host + ":" + service + ": ports below 1024 need root";
  return "cannot bind " + host + ":" + service +
         (error ? std::string(": ") + std::strerror(error) : "");
}

}  // namespace granular::server
