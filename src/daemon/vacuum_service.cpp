#include "vacuum_service.hpp"

#include "listen.hpp"
#include <spdlog/spdlog.h>

#include "binpick/robot/vacuum_line.hpp"

namespace binpick::daemon {

namespace asio = boost::asio;
using asio::ip::tcp;

namespace {
// Held views are kept for the last picks only: the robot asks for the
// destination of the box in its gripper, never of one long gone.
constexpr std::size_t kKeptViews = 16;
// The truth kept for checking reads spans far more than one bin, yet stays bounded in a long run.
constexpr std::size_t kKeptTruth = 4096;

// One robot connection: reads lines, answers each.
class Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(tcp::socket socket, VacuumService& service) : socket_(std::move(socket)), service_(service) {}
  void start() { read(); }

 private:
  void read() {
    auto self = shared_from_this();
    asio::async_read_until(socket_, buffer_, '\n', [this, self](const boost::system::error_code& error, std::size_t n) {
      if (error) return;
      std::string line(asio::buffers_begin(buffer_.data()), asio::buffers_begin(buffer_.data()) + static_cast<long>(n));
      buffer_.consume(n);
      reply_ = service_.handle_line(line);
      asio::async_write(socket_, asio::buffer(reply_), [this, self](const boost::system::error_code& e, std::size_t) {
        if (!e) read();
      });
    });
  }
  tcp::socket socket_;
  VacuumService& service_;
  asio::streambuf buffer_{robot::vacuum::kMaxLine + 1};
  std::string reply_;
};
}  // namespace

VacuumService::VacuumService(sim::SimulatedFrameSource& source, const std::string& host, int port, WorldChanged changed)
    : source_(source), changed_(std::move(changed)), acceptor_(io_) {
  const std::uint16_t bound = listen_on(acceptor_, host, port, "vacuum service");
  accept();
  thread_ = std::thread([this] { io_.run(); });
  spdlog::info("virtual cell: vacuum line service on {}:{}", host, bound);
}

VacuumService::~VacuumService() {
  io_.stop();
  if (thread_.joinable()) thread_.join();
}

void VacuumService::accept() {
  acceptor_.async_accept([this](const boost::system::error_code& error, tcp::socket socket) {
    if (error) return;
    socket.set_option(tcp::no_delay(true));
    std::make_shared<Connection>(std::move(socket), *this)->start();
    accept();
  });
}

std::string VacuumService::handle_line(const std::string& line) {
  namespace vacuum = robot::vacuum;
  const auto parsed = vacuum::parse_command(line);
  if (const auto* error = std::get_if<vacuum::ParseError>(&parsed)) {
    return vacuum::format(vacuum::Reply{vacuum::Err{error->message}});
  }
  const vacuum::Command& command = std::get<vacuum::Command>(parsed);
  if (const auto* grip = std::get_if<vacuum::Grip>(&command)) {
    PickPose pose;
    pose.pick_id = grip->pick_id;
    pose.position_mm = {grip->position_mm[0], grip->position_mm[1], grip->position_mm[2]};
    pose.quaternion_wxyz = grip->quaternion_wxyz;
    sim::PickDecision decision;
    cv::Mat view;
    std::string barcode;
    {
      std::lock_guard world_lock(source_.world_mutex());
      sim::World& world = *source_.world();
      decision = world.judge_pick(pose);
      if (decision.success()) {
        // The scanner sees the box as it hangs from the cup, before it leaves the world.
        view = world.render_barcode_view(decision.box_id, static_cast<int>(grip->pick_id));
        barcode = world.find(decision.box_id)->barcode;
        world.remove_box(decision.box_id);  // the grip is judged: the box leaves the world
        if (changed_) {
          try {
            changed_(world.boxes());
          } catch (const std::exception& error) {
            spdlog::error("virtual cell: cannot keep the bin's state: {}", error.what());
          }
        }
      }
    }
    std::lock_guard lock(mutex_);
    ++stats_.grips;
    const int tries = decision.box_id < 0 ? 0 : ++grips_per_box_[decision.box_id];
    if (decision.box_id < 0) ++stats_.no_box_grips;
    if (tries == 1) ++stats_.boxes_tried;
    if (!decision.success()) {
      ++stats_.refused;
      spdlog::info("virtual cell: pick {} does not hold: {}", grip->pick_id, decision.reason);
      return vacuum::format(vacuum::Reply{vacuum::VacuumReply{false, decision.reason}});
    }
    ++stats_.held;
    if (tries == 1) {
      ++stats_.first_try_held;
      first_try_picks_.insert(grip->pick_id);
      while (first_try_picks_.size() > kKeptTruth) first_try_picks_.erase(first_try_picks_.begin());
    }
    barcodes_[grip->pick_id] = barcode;
    while (barcodes_.size() > kKeptTruth) barcodes_.erase(barcodes_.begin());
    views_[grip->pick_id] = view;
    while (views_.size() > kKeptViews) views_.erase(views_.begin());
    spdlog::info("virtual cell: pick {} holds box {}", grip->pick_id, decision.box_id);
    return vacuum::format(vacuum::Reply{vacuum::VacuumReply{true, {}}});
  }
  const auto& release = std::get<vacuum::Release>(command);
  std::lock_guard lock(mutex_);
  ++stats_.released;
  views_.erase(release.pick_id);
  barcodes_.erase(release.pick_id);  // it never reaches the barcode zone
  if (first_try_picks_.erase(release.pick_id) > 0) --stats_.first_try_held;
  spdlog::warn("virtual cell: the box of pick {} fell out of the gripper, outside the bin", release.pick_id);
  return vacuum::format(vacuum::Reply{vacuum::Ok{}});
}

cv::Mat VacuumService::barcode_view(std::uint32_t pick_id) const {
  std::lock_guard lock(mutex_);
  const auto found = views_.find(pick_id);
  return found == views_.end() ? cv::Mat() : found->second;
}

VacuumStats VacuumService::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::map<std::uint32_t, std::string> VacuumService::held_barcodes() const {
  std::lock_guard lock(mutex_);
  return barcodes_;
}

int VacuumService::boxes_left() const {
  std::lock_guard world_lock(source_.world_mutex());
  int left = 0;
  for (const auto& box : source_.world()->boxes()) left += box.kind == sim::BoxKind::box ? 1 : 0;
  return left;
}

}  // namespace binpick::daemon
