// The RN-41 Bluetooth link as the PC sees it through its serial port (data and command mode).
// See docs/protocol.md, 'RN-41 command mode'.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace armtrack::sim {

class Rn41Model {
 public:
  explicit Rn41Model(bool connected = true) : connected_(connected) {}

  /// Bytes from the PC. Appends what goes on to the board to `to_board` and the module's own
  /// answers to the PC to `to_pc`.
  void from_pc(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& to_board,
               std::vector<std::uint8_t>& to_pc);
  /// Bytes from the board: appended to `to_pc` while connected and in data mode.
  void from_board(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& to_pc);

  bool connected() const { return connected_; }
  bool command_mode() const { return command_mode_; }
  /// Drops the radio link (walking out of range); the PC must reconnect with "C".
  void drop_link() { connected_ = false; }
  void set_remote_address(std::string address) { remote_ = std::move(address); }

 private:
  void command(const std::string& line, std::vector<std::uint8_t>& to_pc);

  bool connected_;
  bool command_mode_ = false;
  int dollars_ = 0;  // '$' seen in a row in data mode (held back until we know)
  std::string line_;
  std::string remote_ = "000666112233";
};

}  // namespace armtrack::sim
