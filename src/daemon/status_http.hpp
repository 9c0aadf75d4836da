#pragma once
// A read-only status page: GET /status answers the daemon's state as JSON
// (for the demo, dashboards and health checks). Runs on the daemon's I/O
// context; nothing here can change the cell.

#include <functional>
#include <memory>
#include <string>
#include <utility>  // before Boost.Asio: its awaitable.hpp uses std::exchange

#include <boost/asio.hpp>

namespace binpick::daemon {

class StatusHttpServer {
 public:
  using Provider = std::function<std::string()>;  ///< the JSON body of /status
  /// Binds host:port (throws naming them on failure) and serves on `io`.
  StatusHttpServer(boost::asio::io_context& io, const std::string& host, int port, Provider provider);
  ~StatusHttpServer();
  void stop();

 private:
  void accept();
  boost::asio::ip::tcp::acceptor acceptor_;
  Provider provider_;
};

}  // namespace binpick::daemon
