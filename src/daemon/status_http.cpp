#include "status_http.hpp"

#include "listen.hpp"
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <spdlog/spdlog.h>

namespace binpick::daemon {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using asio::ip::tcp;

namespace {

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, StatusHttpServer::Provider provider)
      : stream_(std::move(socket)), provider_(std::move(provider)) {}

  void start() {
    stream_.expires_after(std::chrono::seconds(10));
    auto self = shared_from_this();
    http::async_read(stream_, buffer_, request_, [this, self](beast::error_code error, std::size_t) {
      if (error) return;
      respond();
    });
  }

 private:
  void respond() {
    response_.version(request_.version());
    response_.keep_alive(false);
    response_.set(http::field::server, "binpickd");
    if (request_.method() != http::verb::get) {
      response_.result(http::status::method_not_allowed);
      response_.body() = "only GET\n";
    } else if (request_.target() == "/status") {
      response_.result(http::status::ok);
      response_.set(http::field::content_type, "application/json");
      response_.body() = provider_() + "\n";
    } else {
      response_.result(http::status::not_found);
      response_.body() = "try /status\n";
    }
    response_.prepare_payload();
    auto self = shared_from_this();
    http::async_write(stream_, response_, [this, self](beast::error_code, std::size_t) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    });
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  http::response<http::string_body> response_;
  StatusHttpServer::Provider provider_;
};

}  // namespace

StatusHttpServer::StatusHttpServer(asio::io_context& io, const std::string& host, int port, Provider provider)
    : acceptor_(io), provider_(std::move(provider)) {
  const std::uint16_t bound = listen_on(acceptor_, host, port, "status page");
  spdlog::info("status page on http://{}:{}/status", host, bound);
  accept();
}

StatusHttpServer::~StatusHttpServer() { stop(); }

void StatusHttpServer::stop() {
  boost::system::error_code ignored;
  acceptor_.close(ignored);
}

void StatusHttpServer::accept() {
  acceptor_.async_accept([this](const boost::system::error_code& error, tcp::socket socket) {
    if (error) return;
    std::make_shared<Session>(std::move(socket), provider_)->start();
    accept();
  });
}

}  // namespace binpick::daemon
