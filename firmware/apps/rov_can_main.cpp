// rov-can: bench tool for people wiring DroneCAN ESCs.
//   rov-can raw-command --node N --priority P --transfer-id T CMD...   frames of one RawCommand, cansend
//   syntax rov-can decode < candump.log                                          decoded transfers or why
//   they were rejected rov-can send --iface can0 --node N [--repeat K --rate-hz R] CMD...   sends RawCommands
//   on a real interface
//   rov-can nodes --iface can0 [--duration S] [--node N]   node table: listens, asks each node for
//   GetNodeInfo rov-can nodes --log FILE                              node table from a candump log ('-' =
//   stdin)
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "firmware/can_tool/can_tool.hpp"
#include "firmware/util/cli.hpp"
#include "platform/linux/socketcan.hpp"

namespace cli = firmware::cli;
namespace ct = firmware::can_tool;

int main(int argc, char** argv) {
  cli::App app{
      "rov-can: DroneCAN ESC bench tool (RawCommand frames in cansend syntax, candump decoding, sending)"};
  app.require_subcommand(1);
  int node = 10, priority = 8, transfer_id = 0, repeat = 1;
  double rate_hz = 50.0;
  std::string iface;
  std::vector<int> cmds;

  auto* raw =
      app.add_subcommand("raw-command", "print the frames of one RawCommand, one cansend argument per line");
  raw->add_option("--node", node, "source node ID (1..127)")->capture_default_str();
  raw->add_option("--priority", priority, "transfer priority (0 highest .. 31)")->capture_default_str();
  raw->add_option("--transfer-id", transfer_id, "transfer ID (0..31)")->capture_default_str();
  raw->add_option("CMD", cmds, "ESC commands, -8192..8191, one per ESC index")
      ->required()
      ->allow_extra_args();

  auto* dec =
      app.add_subcommand("decode", "read candump lines (default or -L format) on stdin, print transfers");

  auto* snd = app.add_subcommand("send", "send RawCommand transfers on a SocketCAN interface");
  snd->add_option("--iface", iface, "SocketCAN interface, e.g. can0")->required();
  snd->add_option("--node", node, "source node ID (1..127)")->capture_default_str();
  snd->add_option("--priority", priority, "transfer priority (0..31)")->capture_default_str();
  snd->add_option("--transfer-id", transfer_id, "first transfer ID (0..31)")->capture_default_str();
  snd->add_option("--repeat", repeat, "number of transfers (ESCs stop without a fresh command)")
      ->capture_default_str();
  snd->add_option("--rate-hz", rate_hz, "transfer rate when repeating")->capture_default_str();
  snd->add_option("CMD", cmds, "ESC commands, -8192..8191")->required()->allow_extra_args();

  auto* nodes_cmd = app.add_subcommand(
      "nodes", "list the DroneCAN nodes (NodeStatus, GetNodeInfo) of an interface or a candump log");
  std::string log_path;
  double duration_s = 3.0;
  int nodes_node = 127;
  nodes_cmd->add_option("--iface", iface, "SocketCAN interface to listen on and query, e.g. can0");
  nodes_cmd->add_option("--log", log_path, "candump log (default or -L format) to read instead, '-' = stdin");
  nodes_cmd->add_option("--duration", duration_s, "seconds to listen on --iface (0.1..3600)")
      ->capture_default_str();
  nodes_cmd
      ->add_option("--node", nodes_node,
                   "our node ID for GetNodeInfo requests on --iface (1..127; 126, 127: tools)")
      ->capture_default_str();

  try {
    app.parse(argc, argv);
    if (*nodes_cmd) {
      if (iface.empty() == log_path.empty())
        throw std::invalid_argument("nodes: give exactly one of --iface and --log");
      if (!iface.empty()) {
        if (!(duration_s >= 0.1 && duration_s <= 3600.0))
          throw std::invalid_argument("--duration " + (std::ostringstream() << duration_s).str() +
                                      ": must be 0.1..3600 s");
        if (nodes_node < 1 || nodes_node > 127)
          throw std::invalid_argument("--node " + std::to_string(nodes_node) + ": must be 1..127");
        platform::linux_os::SocketCan can;
        if (can.open(iface.c_str()) != hal::Status::kOk) {
          std::cerr << "rov-can nodes: --iface " << iface << ": " << can.error() << "\n";
          return 2;
        }
        ct::NodeMonitor mon(static_cast<uint8_t>(nodes_node));
        const auto now_ns = [] {
          return std::chrono::duration_cast<std::chrono::nanoseconds>(
                     std::chrono::steady_clock::now().time_since_epoch())
              .count();
        };
        const int64_t end = now_ns() + static_cast<int64_t>(duration_s * 1e9);
        int64_t t = now_ns();
        while (t < end) {
          hal::CanFrame f;
          if (can.receive(f, std::min<int64_t>(10'000'000, end - t)) == hal::Status::kOk)
            mon.feed(f, now_ns());
          t = now_ns();
          if (const auto req = mon.next_request(t)) (void)can.send(*req);  // a lost request is retried
        }
        std::cout << ct::format_node_table(mon.table(), now_ns());
        return 0;
      }
      std::ifstream file;
      if (log_path != "-") {
        file.open(log_path);
        if (!file) throw std::invalid_argument("--log " + log_path + ": cannot open");
      }
      std::istream& in = log_path == "-" ? std::cin : file;
      ct::NodeMonitor mon(0);
      std::string line;
      int lineno = 0, bad = 0;
      int64_t last = 0;
      while (std::getline(in, line)) {
        ++lineno;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        hal::CanFrame f;
        int64_t ts = 0;
        std::string err;
        if (!ct::parse_frame_line(line, f, ts, err)) {
          std::cerr << "rov-can nodes: " << log_path << " line " << lineno << ": " << err << "\n";
          ++bad;
          continue;
        }
        last = ts != 0 ? ts : static_cast<int64_t>(lineno) * 1'000'000;
        mon.feed(f, last);
      }
      // "online" as of the log's last frame.
      std::cout << ct::format_node_table(mon.table(), last);
      return bad != 0 ? 2 : 0;
    }
    if (*raw) {
      for (const hal::CanFrame& f : ct::raw_command_frames(node, priority, transfer_id, cmds)) {
        std::cout << ct::format_cansend(f) << "\n";
      }
      return 0;
    }
    if (*dec) {
      ct::Decoder d;
      std::string line;
      int lineno = 0, bad = 0;
      while (std::getline(std::cin, line)) {
        ++lineno;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        hal::CanFrame f;
        int64_t ts = 0;
        std::string err;
        if (!ct::parse_frame_line(line, f, ts, err)) {
          std::cerr << "rov-can decode: stdin line " << lineno << ": " << err << "\n";
          ++bad;
          continue;
        }
        // Without timestamps, treat lines as 1 ms apart so the 2 s transfer timeout stays meaningful.
        const std::string out = d.feed(f, ts != 0 ? ts : static_cast<int64_t>(lineno) * 1'000'000);
        if (!out.empty()) std::cout << out << "\n";
      }
      return bad != 0 ? 2 : 0;
    }
    if (*snd) {
      if (repeat < 1 || rate_hz <= 0.0)
        throw std::invalid_argument("--repeat must be >= 1 and --rate-hz > 0");
      (void)ct::raw_command_frames(node, priority, transfer_id, cmds);  // validate before opening
      platform::linux_os::SocketCan can;
      if (can.open(iface.c_str()) != hal::Status::kOk) {
        std::cerr << "rov-can send: " << can.error() << "\n";
        return 2;
      }
      const auto period = std::chrono::duration<double>(1.0 / rate_hz);
      auto next = std::chrono::steady_clock::now();
      for (int i = 0; i < repeat; ++i) {
        for (const hal::CanFrame& f : ct::raw_command_frames(node, priority, (transfer_id + i) & 31, cmds)) {
          const hal::Status s = can.send(f);
          if (s != hal::Status::kOk) {
            std::cerr << "rov-can send: frame " << ct::format_cansend(f) << ": " << hal::to_string(s) << "\n";
            if (s != hal::Status::kWouldBlock) return 1;
            break;  // full queue: drop the rest of this transfer
          }
        }
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
        std::this_thread::sleep_until(next);
      }
      std::cout << "sent " << repeat << " RawCommand transfer(s) on " << iface << " ("
                << can.counters().tx_frames << " frames, " << can.counters().tx_would_block
                << " dropped on a full queue)\n";
      return 0;
    }
  } catch (const cli::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "rov-can: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rov-can: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
