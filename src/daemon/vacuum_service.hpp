#pragma once
// The virtual cell's physical world as the robot feels it: the vacuum line
// service (robot::vacuum, docs/rapid.md). binpick-robot-sim sends GRIP at the
// pick pose; the world's judge decides from ground truth whether the cup
// seals on a free top face, and a held box leaves the bin. The barcode-zone
// camera's view of the held box is rendered at that moment, for the cell's
// image barcode reader.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <utility>  // before Boost.Asio: its awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <opencv2/core.hpp>

#include "binpick/sim/frame_source.hpp"

namespace binpick::daemon {

// The world's truth about the picks since this daemon started (docs/cell.md,
// "Campaign"): which box each grip landed on, whether it held at the first try.
struct VacuumStats {
  int grips = 0;
  int held = 0;
  int refused = 0;
  int released = 0;        ///< boxes dropped in transit (they fall outside the bin)
  int no_box_grips = 0;    ///< grips with no box top face under the cup
  int boxes_tried = 0;     ///< distinct boxes at least one grip landed on
  int first_try_held = 0;  ///< boxes held at the first grip that landed on them, and not dropped
};

class VacuumService {
 public:
  /// Called, with the world locked, after every change to the boxes (to keep the bin across restarts).
  using WorldChanged = std::function<void(const std::vector<sim::Box>&)>;
  /// Listens on host:port (0 = any free port) on a thread of its own; throws naming host:port on bind failure.
  VacuumService(sim::SimulatedFrameSource& source, const std::string& host, int port, WorldChanged changed = {});
  ~VacuumService();
  VacuumService(const VacuumService&) = delete;
  VacuumService& operator=(const VacuumService&) = delete;

  /// The barcode-zone image of the box held for `pick_id` (empty when none or no barcode).
  cv::Mat barcode_view(std::uint32_t pick_id) const;
  VacuumStats stats() const;
  /// The true barcode of every box held (pick id -> code; the last kKeptTruth picks), to check what was read.
  std::map<std::uint32_t, std::string> held_barcodes() const;
  /// Boxes still in the bin.
  int boxes_left() const;

  /// Handles one line; public for tests.
  std::string handle_line(const std::string& line);

 private:
  void accept();

  sim::SimulatedFrameSource& source_;
  WorldChanged changed_;
  boost::asio::io_context io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  mutable std::mutex mutex_;
  std::map<std::uint32_t, cv::Mat> views_;
  std::map<int, int> grips_per_box_;               ///< box id -> grips that landed on it
  std::set<std::uint32_t> first_try_picks_;        ///< held at the box's first grip (undone by a drop)
  std::map<std::uint32_t, std::string> barcodes_;  ///< pick id -> the held box's true code
  VacuumStats stats_;
  std::thread thread_;
};

}  // namespace binpick::daemon
