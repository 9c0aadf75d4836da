#pragma once
#include <string>

#include "binpick/core/schema.hpp"

namespace binpick::sensors {

/// Recorded frames played back instead of live sensors.
struct ReplayOptions {
  std::string directory;        ///< the recording folder
  std::string at_end = "stop";  ///< what a capture does after the last frame

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("directory", directory, "Recording folder to replay (recording-format.md); --replay DIR overrides it.");
    v.field("at_end", at_end, "After the last frame: stop (captures fail, the bin is reported empty) or loop.",
            schema::one_of({"stop", "loop"}));
  }
};

/// The GigE Vision RGB camera, driven through Aravis.
struct CameraOptions {
  std::string address;                    ///< IPv4 address; opened directly, without discovery
  std::string serial;                     ///< serial number, looked up by discovery when no address is given
  std::string name;                       ///< Aravis device id ("Vendor-Model-Serial"), by discovery
  std::string pixel_format = "BayerRG8";  ///< what the camera sends; demosaiced on the host
  int offset_x = 0;                       ///< ROI left edge (px)
  int offset_y = 0;                       ///< ROI top edge (px)
  int width = 0;                          ///< ROI width (px); 0 = the whole sensor
  int height = 0;                         ///< ROI height (px); 0 = the whole sensor
  double exposure_us = 8000.0;            ///< exposure time
  double gain = 0.0;                      ///< analogue gain in the camera's unit (dB on most GigE cameras)
  std::string trigger = "software";       ///< software: one frame per capture; free_run: live view
  double frame_rate_hz = 10.0;            ///< free-run rate
  int packet_size = 0;                    ///< GVSP packet size in bytes; 0 = negotiate the largest the path allows
  int socket_buffer_bytes = 0;            ///< receive socket buffer; 0 = Aravis' automatic size
  bool packet_resend = true;              ///< ask the camera to resend lost packets
  int buffer_count = 8;                   ///< stream buffers in the pool
  int frame_timeout_ms = 1000;            ///< how long a triggered frame may take
  int watchdog_ms = 2000;                 ///< no frame (or no answer) for this long: reopen the camera
  int reconnect_interval_ms = 250;        ///< pause between attempts to reopen a lost camera

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("address", address, "Camera IPv4 address; opened directly without discovery (preferred in a cell).");
    v.field("serial", serial, "Camera serial number, found by discovery when address is empty.");
    v.field("name", name,
            "Aravis device id (Vendor-Model-Serial), found by discovery when address and serial are "
            "empty.");
    v.field("pixel_format", pixel_format, "Pixel format the camera sends; Bayer formats are demosaiced on the host.",
            schema::one_of({"BayerRG8", "BayerBG8", "BayerGB8", "BayerGR8", "RGB8", "BGR8", "Mono8"}));
    v.field("offset_x", offset_x, "Region of interest: left edge (px).", schema::range(0, 16384));
    v.field("offset_y", offset_y, "Region of interest: top edge (px).", schema::range(0, 16384));
    v.field("width", width, "Region of interest: width (px); 0 = the whole sensor.", schema::range(0, 16384));
    v.field("height", height, "Region of interest: height (px); 0 = the whole sensor.", schema::range(0, 16384));
    v.field("exposure_us", exposure_us, "Exposure time (microseconds).", schema::range(1.0, 1.0e7));
    v.field("gain", gain, "Analogue gain in the camera's unit (dB on most GigE cameras).", schema::range(0.0, 48.0));
    v.field("trigger", trigger, "software: one frame per pick-cycle capture; free_run: continuous live view.",
            schema::one_of({"software", "free_run"}));
    v.field("frame_rate_hz", frame_rate_hz, "Frame rate in free_run.", schema::range(0.1, 200.0));
    v.field("packet_size", packet_size,
            "GVSP packet size (bytes; 9000 with jumbo frames); 0 = negotiate the largest "
            "the network path allows.",
            schema::range(0, 16384));
    v.field("socket_buffer_bytes", socket_buffer_bytes,
            "Stream socket receive buffer (bytes; capped by "
            "net.core.rmem_max); 0 = Aravis' automatic size.",
            schema::range(0, 1 << 30));
    v.field("packet_resend", packet_resend, "Ask the camera to resend lost stream packets.");
    v.field("buffer_count", buffer_count, "Stream buffers in the pool.", schema::range(2, 64));
    v.field("frame_timeout_ms", frame_timeout_ms, "How long a triggered frame may take to arrive (ms).",
            schema::range(10, 60000));
    v.field("watchdog_ms", watchdog_ms,
            "No frame or no control answer for this long: tear down and reopen the "
            "camera, re-applying every setting (ms).",
            schema::range(100, 60000));
    v.field("reconnect_interval_ms", reconnect_interval_ms, "Pause between attempts to reopen a lost camera (ms).",
            schema::range(10, 60000));
  }
};

/// The UVC-class ToF depth sensor on USB, driven through libusb.
struct TofOptions {
  int vendor_id = 0x1d6b;           ///< USB idVendor
  int product_id = 0x0107;          ///< USB idProduct
  std::string serial;               ///< iSerialNumber; empty = the first matching device
  std::string format = "Z16";       ///< Z16 (depth) or Y16 (16-bit grey carrying depth)
  int width = 224;                  ///< depth image width (px)
  int height = 172;                 ///< depth image height (px)
  double frame_rate_hz = 30.0;      ///< frame interval negotiated in probe/commit
  bool amplitude = false;           ///< each frame carries the amplitude image below the depth image
  int transfer_size = 0;            ///< bytes per bulk read; 0 = the device's dwMaxPayloadTransferSize
  int transfer_timeout_ms = 100;    ///< one bulk read
  int frame_timeout_ms = 1000;      ///< no complete frame for this long: reopen the device
  int reconnect_interval_ms = 250;  ///< pause between searches for an unplugged device

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("vendor_id", vendor_id, "USB idVendor of the ToF sensor (YAML accepts 0x1d6b).", schema::range(0, 0xffff));
    v.field("product_id", product_id, "USB idProduct of the ToF sensor.", schema::range(0, 0xffff));
    v.field("serial", serial, "USB serial number; empty = the first device with this VID:PID.");
    v.field("format", format, "Uncompressed 16-bit format to negotiate: Z16 (depth) or Y16.",
            schema::one_of({"Z16", "Y16"}));
    v.field("width", width, "Depth image width (px).", schema::range(1, 4096));
    v.field("height", height, "Depth image height (px).", schema::range(1, 4096));
    v.field("frame_rate_hz", frame_rate_hz, "Frame rate negotiated with probe/commit.", schema::range(1.0, 120.0));
    v.field("amplitude", amplitude,
            "Each frame carries the amplitude image stacked below the depth image (the "
            "frame descriptor is then twice as high).");
    v.field("transfer_size", transfer_size,
            "Bytes per bulk read; 0 = the dwMaxPayloadTransferSize the device "
            "committed.",
            schema::range(0, 1 << 24));
    v.field("transfer_timeout_ms", transfer_timeout_ms, "Timeout of one bulk read (ms).", schema::range(5, 10000));
    v.field("frame_timeout_ms", frame_timeout_ms, "No complete frame for this long: close and reopen the device (ms).",
            schema::range(50, 60000));
    v.field("reconnect_interval_ms", reconnect_interval_ms, "Pause between searches for an unplugged sensor (ms).",
            schema::range(10, 60000));
  }
};

/// Pairing of one RGB and one depth frame per capture.
struct PairingOptions {
  double max_skew_ms = 40.0;  ///< larger |t_rgb - t_depth| is stale and never paired
  int attempts = 3;           ///< captures tried before a capture reports stale
  int depth_frames = 4;       ///< consecutive depth frames averaged into the capture's one

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("max_skew_ms", max_skew_ms,
            "Largest time between the RGB and the depth frame of a pair (ms); a pair "
            "further apart is stale and is never used.",
            schema::range(0.1, 1000.0));
    v.field("attempts", attempts, "Captures tried before a capture reports stale.", schema::range(1, 10));
    v.field("depth_frames", depth_frames,
            "Depth frames averaged into each capture: the paired one and the next ones (the ToF range noise is "
            "temporal: 4 frames halve it, and a pixel lost in one frame is read from the others; each frame adds "
            "one ToF frame period to the capture). Live, emulated and sim sources; a replay plays what was "
            "recorded. 1 = no averaging.",
            schema::range(1, 16));
  }
};

/// The emulated devices (--sensors emulated): the real drivers against a fake
/// GigE camera on loopback and a umockdev USB device.
struct EmulatedOptions {
  std::string recording;                ///< frames the devices serve; empty = a synthetic scene
  std::string interface = "127.0.0.1";  ///< where the fake GigE camera listens

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("recording", recording,
            "Recording whose frames the emulated devices serve (its calibration is used); "
            "empty = a synthetic scene.");
    v.field("interface", interface, "Address of a local interface the fake GigE camera listens on.");
  }
};

/// Where the frames come from.
struct SensorsOptions {
  std::string source = "real";   ///< real | replay | sim | emulated
  std::string calibration_file;  ///< intrinsics and extrinsics of the live sensors
  ReplayOptions replay;
  CameraOptions camera;
  TofOptions tof;
  PairingOptions pairing;
  EmulatedOptions emulated;

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("source", source,
            "Frame source: real (GigE camera and USB ToF sensor), replay (a recording), sim (the virtual cell) or "
            "emulated (the real drivers against emulated devices). --replay, --sim and --sensors override it.",
            schema::one_of({"real", "replay", "sim", "emulated"}));
    v.field("calibration_file", calibration_file,
            "Calibration of the live sensors (YAML with the rgb, depth, T_rgb_depth, T_base_depth and bin keys of "
            "recording.yaml); intrinsics come from here, never from the devices. Required for source real.");
    v.section("replay", replay, "Playback of recorded frames.");
    v.section("camera", camera, "The GigE Vision RGB camera (Aravis).");
    v.section("tof", tof, "The UVC ToF depth sensor on USB (libusb).");
    v.section("pairing", pairing, "Pairing of the RGB and the depth frame of one capture.");
    v.section("emulated", emulated, "The emulated devices behind source emulated.");
  }
};

}  // namespace binpick::sensors
