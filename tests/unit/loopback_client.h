#pragma once
// Test clients over loopback for the servers' connection limits: a TCP connection from a chosen
// 127.0.0.x address (each a client address of its own to a server on 127.0.0.1: Linux routes
// all of 127/8 to lo), and a wait for the server to close a connection.
#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <chrono>
#include <functional>
#include <string>

namespace holonav::testing {

/// A TCP connection on `io` from the loopback address `local` to 127.0.0.1:port.
inline boost::asio::ip::tcp::socket ConnectFrom(boost::asio::io_context& io,
                                                const std::string& local, unsigned short port) {
  using tcp = boost::asio::ip::tcp;
  tcp::socket socket(io);
  socket.open(tcp::v4());
  socket.bind(tcp::endpoint(boost::asio::ip::make_address(local), 0));
  socket.connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port));
  return socket;
}

/// Whether the server closes `socket` (what it sends first is read and dropped), running `io`
/// until it does; a guard of 60 s against a test that would hang, not a time a test measures.
inline bool ClosedByServer(boost::asio::io_context& io, boost::asio::ip::tcp::socket& socket) {
  boost::system::error_code result = boost::asio::error::would_block;
  std::array<char, 4096> buffer;
  std::function<void()> read = [&] {
    socket.async_read_some(boost::asio::buffer(buffer),
                           [&](boost::system::error_code ec, std::size_t) {
                             if (ec)
                               result = ec;
                             else
                               read();
                           });
  };
  read();
  io.restart();
  io.run_for(std::chrono::seconds(60));
  if (result == boost::asio::error::would_block) {
    socket.cancel();
    io.restart();
    io.run();
    return false;
  }
  return result == boost::asio::error::eof || result == boost::asio::error::connection_reset;
}

}  // namespace holonav::testing
