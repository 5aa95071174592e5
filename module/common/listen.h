#pragma once
// Opening a listening TCP socket for a server (Boost.Asio; header-only, so that common/ itself
// needs no Boost). Errors name the server and the address: "http: cannot listen on
// 0.0.0.0:8080: Address already in use".

#include <boost/asio/ip/tcp.hpp>
#include <string>

#include "common/result.h"

namespace holonav::common {

/// Binds and listens; on success the port in use (the one picked, for port 0).
inline Result<unsigned short> Listen(boost::asio::ip::tcp::acceptor& acceptor,
                                     const std::string& address, unsigned short port,
                                     const std::string& server) {
  boost::system::error_code ec;
  const auto ip = boost::asio::ip::make_address(address, ec);
  if (ec) return Error{server + ": bad listen address \"" + address + "\""};
  const boost::asio::ip::tcp::endpoint endpoint(ip, port);
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(boost::asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(endpoint, ec);
  if (!ec) acceptor.listen(boost::asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return Error{server + ": cannot listen on " + address + ":" + std::to_string(port) + ": " +
                 ec.message()};
  }
  return acceptor.local_endpoint().port();
}

}  // namespace holonav::common
