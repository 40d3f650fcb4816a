// A blocking HTTP/1.1 client on raw sockets, for the setup page's tests: it sends exactly the
// bytes given (so a test can send a malformed request) and reads the answer to the end.
#pragma once

#include <string>
#include <string_view>

namespace fs::testing {

struct HttpReply {
  int status = 0;  // 0: no answer (connection refused, nothing read)
  std::string headers;
  std::string body;
  // The value of header `name` (case-insensitive), or empty.
  std::string Header(std::string_view name) const;
};

// Sends `raw` to 127.0.0.1:port and reads until the server closes the connection (or
// max_bytes arrive, or timeout_ms passes without data).
HttpReply SendRaw(int port, std::string_view raw, size_t max_bytes = 1 << 22,
                  int timeout_ms = 5000);
HttpReply Get(int port, std::string_view path, std::string_view extra_headers = {});
// application/x-www-form-urlencoded.
HttpReply Post(int port, std::string_view path, std::string_view body,
               std::string_view extra_headers = {});

}  // namespace fs::testing
