#include "support/http_client.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <string>

namespace fs::testing {

std::string HttpReply::Header(std::string_view name) const {
  size_t at = 0;
  while (at < headers.size()) {
    const size_t end = headers.find("\r\n", at);
    const std::string_view line(headers.data() + at,
                                (end == std::string::npos ? headers.size() : end) - at);
    const size_t colon = line.find(':');
    if (colon == name.size()) {
      bool same = true;
      for (size_t i = 0; i < colon; ++i) {
        same &= std::tolower(static_cast<unsigned char>(line[i])) ==
                std::tolower(static_cast<unsigned char>(name[i]));
      }
      if (same) {
        std::string_view v = line.substr(colon + 1);
        while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
        return std::string(v);
      }
    }
    if (end == std::string::npos) break;
    at = end + 2;
  }
  return {};
}

HttpReply SendRaw(int port, std::string_view raw, size_t max_bytes, int timeout_ms) {
  HttpReply reply;
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return reply;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return reply;
  }
  size_t sent = 0;
  while (sent < raw.size()) {
    const ssize_t n = ::send(fd, raw.data() + sent, raw.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may answer (413) and close before it has read it all
    sent += static_cast<size_t>(n);
  }
  std::string all;
  char buf[16384];
  while (all.size() < max_bytes) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    all.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  const size_t head_end = all.find("\r\n\r\n");
  if (all.compare(0, 5, "HTTP/") != 0 || head_end == std::string::npos) return reply;
  reply.status = std::atoi(all.c_str() + all.find(' ') + 1);
  reply.headers = all.substr(0, head_end);
  reply.body = all.substr(head_end + 4);
  return reply;
}

HttpReply Get(int port, std::string_view path, std::string_view extra_headers) {
  std::string r = "GET " + std::string(path) + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" +
                  std::string(extra_headers) + "Connection: close\r\n\r\n";
  return SendRaw(port, r);
}

HttpReply Post(int port, std::string_view path, std::string_view body,
               std::string_view extra_headers) {
  std::string r = "POST " + std::string(path) + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" +
                  "Content-Type: application/x-www-form-urlencoded\r\nContent-Length: " +
                  std::to_string(body.size()) + "\r\n" + std::string(extra_headers) +
                  "Connection: close\r\n\r\n" + std::string(body);
  return SendRaw(port, r);
}

}  // namespace fs::testing
