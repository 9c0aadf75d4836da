#pragma once
// Opening a listening TCP socket for the daemon's side services (status page, vacuum line).

#include <cstdint>
#include <stdexcept>
#include <string>

#include <boost/asio/ip/tcp.hpp>

namespace binpick::daemon {

/// Binds and listens `acceptor` on host:port (port 0: any free one) and returns the bound port;
/// throws std::runtime_error naming `service`, host and port when it cannot.
inline std::uint16_t listen_on(boost::asio::ip::tcp::acceptor& acceptor, const std::string& host, int port,
                               const std::string& service) {
  namespace asio = boost::asio;
  try {
    const asio::ip::tcp::endpoint endpoint(asio::ip::make_address(host), static_cast<unsigned short>(port));
    acceptor.open(endpoint.protocol());
    acceptor.set_option(asio::socket_base::reuse_address(true));
    acceptor.bind(endpoint);
    acceptor.listen();
  } catch (const std::exception& error) {
    throw std::runtime_error(service + ": cannot listen on " + host + ":" + std::to_string(port) + ": " + error.what());
  }
  return acceptor.local_endpoint().port();
}

}  // namespace binpick::daemon
