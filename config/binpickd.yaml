# binpick configuration: every key with its value. Generated from the schema
# (binpickd --dump-config); see docs/configuration.md for the reference.

# Logging.
log:
  # Minimum level written: trace, debug, info, warn, error, critical or off. The command line's
  # --log-level wins over it. [one of: trace, debug, info, warn, error, critical, off]
  level: "info"
  # Where log lines go: auto (journald when started by systemd, the console otherwise), console or
  # journald. [one of: auto, console, journald]
  sink: "auto"

# The TCP link to the RAPID program (robot-protocol.md).
robot:
  # Address the robot server binds (--listen HOST:PORT overrides it).
  listen_host: "0.0.0.0"
  # TCP port the robot server binds; 0 lets the system pick a free port. [0 to 65535]
  listen_port: 5100
  # IP addresses of the robot controllers allowed to connect; empty lets anyone in (a warning is
  # logged).
  allowed_clients: []
  # A robot session silent for longer than this is dropped (the robot sends STATUS every 5 s while
  # waiting). [1 to 3600]
  session_timeout_s: 30
  # Reference yaw of the tool x axis in the base frame; poses are turned by 180 deg to stay within
  # +-90 deg of it. [-180 to 180]
  reference_yaw_deg: 0
  # A frame whose first bytes arrived but that is still incomplete after this long is answered with
  # ERROR and the connection closed. [0.05 to 60]
  frame_timeout_s: 2
  # Enable TCP keepalive on robot connections so that a controller that vanished is noticed.
  tcp_keepalive: true
  # Idle seconds before the first TCP keepalive probe. [1 to 3600]
  keepalive_idle_s: 5
  # Connections without a session (before HELLO) kept open at once; more are closed at once. [1 to
  # 64]
  max_pending_connections: 4

# The RGB camera and the ToF sensor, or what stands in for them.
sensors:
  # Frame source: real (GigE camera and USB ToF sensor), replay (a recording), sim (the virtual
  # cell) or emulated (the real drivers against emulated devices). --replay, --sim and --sensors
  # override it. [one of: real, replay, sim, emulated]
  source: "real"
  # Calibration of the live sensors (YAML with the rgb, depth, T_rgb_depth, T_base_depth and bin
  # keys of recording.yaml); intrinsics come from here, never from the devices. Required for source
  # real.
  calibration_file: ""
  # Playback of recorded frames.
  replay:
    # Recording folder to replay (recording-format.md); --replay DIR overrides it.
    directory: ""
    # After the last frame: stop (captures fail, the bin is reported empty) or loop. [one of: stop,
    # loop]
    at_end: "stop"
  # The GigE Vision RGB camera (Aravis).
  camera:
    # Camera IPv4 address; opened directly without discovery (preferred in a cell).
    address: ""
    # Camera serial number, found by discovery when address is empty.
    serial: ""
    # Aravis device id (Vendor-Model-Serial), found by discovery when address and serial are empty.
    name: ""
    # Pixel format the camera sends; Bayer formats are demosaiced on the host. [one of: BayerRG8,
    # BayerBG8, BayerGB8, BayerGR8, RGB8, BGR8, Mono8]
    pixel_format: "BayerRG8"
    # Region of interest: left edge (px). [0 to 16384]
    offset_x: 0
    # Region of interest: top edge (px). [0 to 16384]
    offset_y: 0
    # Region of interest: width (px); 0 = the whole sensor. [0 to 16384]
    width: 0
    # Region of interest: height (px); 0 = the whole sensor. [0 to 16384]
    height: 0
    # Exposure time (microseconds). [1 to 1e+07]
    exposure_us: 8000
    # Analogue gain in the camera's unit (dB on most GigE cameras). [0 to 48]
    gain: 0
    # software: one frame per pick-cycle capture; free_run: continuous live view. [one of: software,
    # free_run]
    trigger: "software"
    # Frame rate in free_run. [0.1 to 200]
    frame_rate_hz: 10
    # GVSP packet size (bytes; 9000 with jumbo frames); 0 = negotiate the largest the network path
    # allows. [0 to 16384]
    packet_size: 0
    # Stream socket receive buffer (bytes; capped by net.core.rmem_max); 0 = Aravis' automatic size.
    # [0 to 1.07374e+09]
    socket_buffer_bytes: 0
    # Ask the camera to resend lost stream packets.
    packet_resend: true
    # Stream buffers in the pool. [2 to 64]
    buffer_count: 8
    # How long a triggered frame may take to arrive (ms). [10 to 60000]
    frame_timeout_ms: 1000
    # No frame or no control answer for this long: tear down and reopen the camera, re-applying
    # every setting (ms). [100 to 60000]
    watchdog_ms: 2000
    # Pause between attempts to reopen a lost camera (ms). [10 to 60000]
    reconnect_interval_ms: 250
  # The UVC ToF depth sensor on USB (libusb).
  tof:
    # USB idVendor of the ToF sensor (YAML accepts 0x1d6b). [0 to 65535]
    vendor_id: 7531
    # USB idProduct of the ToF sensor. [0 to 65535]
    product_id: 263
    # USB serial number; empty = the first device with this VID:PID.
    serial: ""
    # Uncompressed 16-bit format to negotiate: Z16 (depth) or Y16. [one of: Z16, Y16]
    format: "Z16"
    # Depth image width (px). [1 to 4096]
    width: 224
    # Depth image height (px). [1 to 4096]
    height: 172
    # Frame rate negotiated with probe/commit. [1 to 120]
    frame_rate_hz: 30
    # Each frame carries the amplitude image stacked below the depth image (the frame descriptor is
    # then twice as high).
    amplitude: false
    # Bytes per bulk read; 0 = the dwMaxPayloadTransferSize the device committed. [0 to 1.67772e+07]
    transfer_size: 0
    # Timeout of one bulk read (ms). [5 to 10000]
    transfer_timeout_ms: 100
    # No complete frame for this long: close and reopen the device (ms). [50 to 60000]
    frame_timeout_ms: 1000
    # Pause between searches for an unplugged sensor (ms). [10 to 60000]
    reconnect_interval_ms: 250
  # Pairing of the RGB and the depth frame of one capture.
  pairing:
    # Largest time between the RGB and the depth frame of a pair (ms); a pair further apart is stale
    # and is never used. [0.1 to 1000]
    max_skew_ms: 40
    # Captures tried before a capture reports stale. [1 to 10]
    attempts: 3
    # Depth frames averaged into each capture: the paired one and the next ones (the ToF range noise
    # is temporal: 4 frames halve it, and a pixel lost in one frame is read from the others; each
    # frame adds one ToF frame period to the capture). Live, emulated and sim sources; a replay
    # plays what was recorded. 1 = no averaging. [1 to 16]
    depth_frames: 4
  # The emulated devices behind source emulated.
  emulated:
    # Recording whose frames the emulated devices serve (its calibration is used); empty = a
    # synthetic scene.
    recording: ""
    # Address of a local interface the fake GigE camera listens on.
    interface: "127.0.0.1"

# Box detection and pick ranking.
perception:
  # Pipeline profile: fast (organized-grid pipeline, the default) or paper (the published method,
  # step by step). [one of: fast, paper]
  profile: "fast"
  # RGB segmentation of box faces, per profile.
  segmentation:
    # RGB segmentation of the paper profile (auto-Canny, contours, hierarchy).
    paper:
      # Gaussian smoothing kernel size (px, odd); the paper uses 3. [1 to 15]
      gaussian_kernel: 3
      # Auto-Canny: lower = (1 - sigma) * median, upper = (1 + sigma) * median of the ROI grey
      # levels. [0 to 1]
      canny_sigma: 0.33
      # Sobel aperture (3, 5 or 7) applied to the Canny edge map; the non-zero gradient widens each
      # edge line and closes breaks of up to aperture - 1 pixels before contours are traced. [3 to
      # 7]
      sobel_kernel: 3
      # Smallest contour area kept (px^2) at 2048x1536; scaled with the image's pixel count. [at
      # least 0]
      min_area_px_at_2k: 2500
      # Contours enclosing more than this share of the ROI are the bin itself (rim, walls, floor
      # outline), not a box; the contours inside them stay. [0 to 1]
      max_roi_share: 0.5
    # RGB segmentation of the fast profile (long valley barriers, rectangle hypotheses).
    fast:
      # The image is downscaled to this width before segmenting (px; never upscaled). Polygons are
      # mapped back to full resolution. [128 to 8192]
      working_width: 1024
      # Gaussian sigma before the Hessian valley filter (working px). [0.3 to 5]
      valley_sigma_px: 1
      # Barrier thresholds: percentiles of the valley strength in the ROI, one region hypothesis set
      # per level. [50 to 99.9]
      valley_percentiles: [87, 90, 93]
      # Per level, the threshold is at least this share of the 99.5th percentile of the valley
      # strength (keeps plain floors' noise out). [0 to 1]
      valley_strong_fractions: [0.1, 0.15, 0.22]
      # A valley network is a barrier when it spans at least this share of the ROI diagonal (print
      # is shorter). [0 to 1]
      min_barrier_extent: 0.05
      # Regions smaller than this share of the ROI area are ignored. [0 to 1]
      min_region_fraction: 0.002
      # Regions larger than this share of the ROI area are background. [0 to 1]
      max_region_fraction: 0.35
      # Regions that fill their minimum-area rectangle at least this well define the dominant box
      # size. [0 to 1]
      reference_fill: 0.85
      # Hypotheses that fill their rectangle less than this are dropped. [0 to 1]
      min_fill: 0.6
      # Regions smaller than this share of the dominant box area are dropped. [0 to 1]
      min_size_ratio: 0.5
      # Regions larger than this multiple of the dominant box area are split into a grid of boxes.
      # [1 to 10]
      split_size_ratio: 1.6
      # Most boxes along one side of a split region. [1 to 10]
      max_split: 4
      # Largest summed relative error of a split cell's sides against the dominant box sides. [0 to
      # 2]
      split_tolerance: 0.4
      # Share of each cut line that must lie on a valley for a split to be accepted. [0 to 1]
      min_split_support: 0.25
      # Score factor exp(-size_weight * log size error) against the dominant box. [0 to 20]
      size_weight: 2
      # Hypotheses scoring less than this are dropped. [0 to 1]
      min_score: 0.3
      # A hypothesis overlapping a better-scored one by more than this IoU is dropped. [0 to 1]
      max_overlap_iou: 0.3
      # A free cell of a found face's size right next to it becomes a face when each of its sides
      # lies this much on valleys (faces whose seams never closed); 1 = never. [0 to 1]
      completion_support: 0.7
      # When at least three faces form a group, drop faces with no neighbouring face (paper sheets,
      # machine parts). Turn off for bins with scattered boxes.
      require_neighbours: true
      # Two faces are neighbours when their centres are closer than this times the dominant long
      # side. [0.5 to 10]
      neighbour_distance: 1.5
      # Grows each rectangle side by the seam's half-width (working px), so outlines meet at the
      # seam centre. [0 to 10]
      outline_growth_px: 1.5
  # Usable range of the ToF readings.
  depth_range:
    # Depth readings nearer than this are ignored (m). [0 to 10]
    min_m: 0.2
    # Depth readings farther than this are ignored (m). [0.01 to 20]
    max_m: 3
  # The bin walls' multipath bias, removed from the depth before both profiles' stages.
  multipath:
    # Range bias of the bin walls' multipath at a wall (mm), removed from every reading inside the
    # bin below its rim before any stage sees the depth; it falls off as exp(-d / decay_m) with the
    # distance d to the nearest wall. Measure it on an empty bin with binpick-multipath; the default
    # is the simulated sensor's. 0 = no correction (also when the calibration has no bin). [0 to 50]
    wall_bias_mm: 4
    # Distance from the wall over which the multipath bias falls to 1/e (m). [0.001 to 0.5]
    decay_m: 0.05
  # 3D localization of the fast profile (organized grid, RGB outline).
  fast:
    # Run the fast RGB segmenter and keep faces within its segments. Off: faces come from depth, are
    # cut along RGB seams and outlined from depth (much faster; the segmenter is tuned for packed
    # pallets).
    use_segmenter: false
    # The depth image cut to the bin.
    bin_crop:
      # Drop depth readings outside the bin's rectangle (in the depth image) before any other stage.
      # Needs the bin in the calibration; without one the whole frame is used.
      enabled: true
      # Kept beyond the bin's inner walls, at floor and at rim height (m): the wall tops and a
      # little of what lies around them. [0 to 0.5]
      margin_m: 0.04
      # Points measured beyond the bin's inner walls and more than 10 mm below its rim (the walls'
      # inner faces, the floor around the bin) join no region: a box pressed against a wall meets
      # the wall's face at its own height, and its region grew over that strip and out of the bin.
      # Needs the bin in the calibration.
      no_growth_on_walls: true
    # Saturated patches of glossy faces rebuilt from their rim.
    saturation_fill:
      # Fill saturated patches (no depth, saturated amplitude: glossy faces facing the sensor) from
      # the plane of the face's rim around them. Needs the amplitude image (sensors.tof.amplitude).
      enabled: true
      # Amplitude (counts) at or above which a pixel without depth is saturated. [1 to 65535]
      saturated_amplitude: 1500
      # Saturated patches of fewer pixels are left to the hole filler. [1 to 10000]
      min_patch_px: 6
      # Width of the rim read around a patch (pixels). [1 to 5]
      rim_px: 2
      # Rim pixels this near the face's plane (square to the ray through the patch's centre, at the
      # rim's median distance), or within 2.5 times their RMS if that is more, lie on the face (m).
      # [0.001 to 0.1]
      rim_tolerance_m: 0.012
      # Share of the rim that must lie on the face. [0 to 1]
      min_rim_share: 0.25
      # Of 8 directions around the patch, how many the face's rim must cover (a neighbour's face
      # touches one side only). [1 to 8]
      min_sectors: 5
      # The face's rim must lie within this RMS of its plane (m); a face turned away from the sensor
      # does not saturate, and its rim does not lie square to the ray. [0.0005 to 0.05]
      max_rms_m: 0.015
      # Fill at the nearest level the rim holds in min_sectors directions and min_rim_share of its
      # pixels (within rim_tolerance_m, or twice the frame's noise), not at the rim's median: around
      # a small glossy face lying on a larger box the rim also sees the box below, and the median
      # lies between the two.
      nearest_level: true
      # A nearest level held on fewer sides than min_sectors is still the face's when it is the
      # face's own unsaturated margin: for min_margin_share of its rim pixels, the depth this many
      # pixels further out from the patch lies beyond the level (or is missing). A thin glossy box
      # lying on another, overhanging it, shows its margin where it overhangs and the box below
      # elsewhere; a neighbour's edge goes on at its level. 0 = never. [0 to 20]
      margin_probe_px: 3
      # Share of the nearest level's rim pixels beyond which the depth must drop (margin_probe_px).
      # [0 to 1]
      min_margin_share: 0.8
      # Of 8 directions around the patch, how many the face's margin must cover (margin_probe_px).
      # [1 to 8]
      min_margin_sectors: 2
      # A level the patch runs round (most of its rim pixels on it inside the patch's convex hull)
      # is a box lying on the glossy face, or a matte label on it: the face is filled at the lower
      # level of the rim outside the patch instead where, for this share of that level's pixels, the
      # depth drops margin_probe_px further out (the face's own margin). A label on a face saturated
      # to its edges has the floor or a lower box outside, which goes on. [0 to 1]
      enclosed_margin_share: 0.5
      # A patch whose rim holds no plane all round (min_rim_share, min_sectors, max_rms_m) is still
      # filled where the rim's nearest level is the face's own margin (min_margin_sectors,
      # min_margin_share): a glossy box lying across another has the box below on some sides of its
      # patch and the floor on the others. Unfilled, the patch left the box below looking free, and
      # it was offered and failed (cell seed 136). The margin's pixels mix the top with what lies
      # beyond it: a single frame's level can be 10 mm low (held-out seed 303), an averaged one's
      # was 2 mm. Needs nearest_level.
      margin_alone: true
      # A glossy box lying on a glossy face can saturate to its edges: the rim holds the face below
      # all round, and the box's own edge shows only as a few pixels mixing its top with the face,
      # well above it (more than twice the level window). At least this many of them, on
      # min_margin_sectors sides, with the depth dropping margin_probe_px beyond them
      # (min_margin_share), make the patch that box's top, filled at the nearest of those pixels but
      # one; otherwise the face below is filled in and offered though something lies on it (cell
      # seed 99: 9 such pixels, the level 2 mm off). A taller neighbour's edge goes on beyond its
      # pixels. 0 = never. Needs nearest_level. [0 to 1000]
      min_higher_margin_px: 6
    # Edge-preserving depth smoothing.
    smoothing:
      # Smooth the depth image before normals and planes.
      enabled: true
      # Filter window (pixels). [3 to 15]
      diameter_px: 7
      # Depth differences well beyond this are edges and are kept (m); with noise_factor, the most
      # it is. [0.0005 to 0.1]
      sigma_depth_m: 0.03
      # The depth sigma follows the frame's own noise (estimated from second differences along the
      # rows): this many times it, at most sigma_depth_m, at least 3 mm. A single ToF frame (~13 mm
      # at the bin) gets about 24 mm; a capture averaging 4 frames (~7 mm) gets 13 mm, which keeps
      # the 20 mm step of a thin box lying on another (at 2.25, 16 mm, some still merged). 0:
      # sigma_depth_m always. [0 to 10]
      noise_factor: 1.8
      # Spatial sigma (pixels). [0.3 to 10]
      sigma_space_px: 2.5
    # Filling of depth dropouts.
    hole_filling:
      # Fill missing depth pixels from their neighbours.
      enabled: true
      # Fill passes; each reaches one pixel further into a hole. [0 to 10]
      passes: 2
      # Of the 8 neighbours, how many must have a reading. [1 to 8]
      min_neighbours: 4
      # Neighbours must agree within this, else the hole is on an edge (m). [0.0005 to 0.2]
      max_spread_m: 0.01
    # Normals from pixel neighbourhoods.
    normals:
      # Half-width of the central-difference stencil (pixels). [1 to 8]
      step_px: 3
      # A neighbour farther than this lies across a depth edge (m). [0.001 to 0.5]
      max_depth_jump_m: 0.02
      # Average each normal with its continuous 3x3 neighbours.
      smooth: true
    # Faces grown over the grid.
    region_growing:
      # Largest normal angle between joined neighbours (deg). [0.5 to 60]
      max_angle_deg: 20
      # Largest distance of a neighbour from the pixel's tangent plane (m). [0.0005 to 0.1]
      max_plane_distance_m: 0.012
      # Largest distance of a joined pixel from the region's mean plane; stops growth over ramps of
      # mixed pixels (m, 0 = off). [0 to 0.5]
      max_region_distance_m: 0.008
      # Regions with fewer depth pixels are dropped. [3 to 100000]
      min_region_px: 12
      # Never join pixels that the RGB segmentation puts on different faces (splits adjacent boxes).
      respect_segments: true
      # The limits above (and normals.max_depth_jump_m) are set for frames of this depth noise (m,
      # as the smoothing measures it: ~13.7 mm for single frames at 1 % at 1 m); a noisier frame
      # widens them by the square root of the ratio, at most 2x (a 1.5 % sensor: 1.16x). Without it,
      # small tops of a noisier sensor break up into fragments. 0 = fixed. [0 to 0.1]
      noise_reference_m: 0.014
    # Fragments of one face joined by their RGB segment.
    segment_merge:
      # Join regions that lie on the same RGB segment and the same plane.
      enabled: true
      # Regions outside any RGB segment are joined when on one plane, their grid boxes are this
      # close and nothing lower lies between their centres (else two boxes of one height would
      # join). [0 to 50]
      max_gap_px: 4
      # A region belongs to the segment that this share of its labelled pixels carries. [0 to 1]
      min_label_share: 0.5
      # Largest angle between the planes of joined regions (deg). [0 to 45]
      max_angle_deg: 5
      # Largest distance of one region's centroid from the other's plane (m). [0 to 0.1]
      max_offset_m: 0.008
      # Two regions whose planes both lie within this of the bin floor's plane are joined when their
      # centroids' heights above the floor agree within max_offset_m, whatever the angle between
      # their planes: over dark print the ToF's weaker return doubles its noise, and a box's top
      # broke into two regions whose planes stood 9 deg apart, the smaller one's tilt uncertain by
      # that much (deg; 0 = planes compared only by max_angle_deg and max_offset_m). [0 to 45]
      level_tilt_deg: 10
      # Two regions joined by their heights (level_tilt_deg) together fill their minimum-area
      # rectangle on the grid at least this well: the two parts of one box's top make one rectangle
      # (0.81 measured), two boxes of one height side by side, offset along their common side, do
      # not (0.67: joined at 0.6, the seam split then cut them 11 mm off); equal boxes pressed
      # together make a rectangle too, and the seam split cuts them. [0 to 1]
      min_level_fill: 0.7
    # Regions that are not rectangles cut through their concave corners.
    concave_split:
      # Cut regions that are not rectangles (touching boxes of nearly one height) through their
      # concave corners.
      enabled: true
      # Regions with fewer grid pixels are not cut. [10 to 100000]
      min_region_pixels: 150
      # Regions with more grid pixels are the floor or a wall and are not cut. [10 to 1e+06]
      max_region_pixels: 6000
      # A region filling more than this share of its minimum-area rectangle is one face. [0.1 to 1]
      max_fill: 0.85
      # A concave corner reaches at least this far into the hull (grid pixels). [0.5 to 50]
      min_defect_px: 2.5
      # Each part of a cut holds at least this many grid pixels. [1 to 100000]
      min_part_pixels: 40
      # A cut is made when the parts fill their rectangles this much better than the region fills
      # its own. [0 to 1]
      min_gain: 0.05
      # Depth in the region's convex hull this far above its plane is a box lying on it; a quarter
      # of the hull outside the region that high, or half of it without depth, and it is not cut
      # (m). [0.001 to 0.5]
      occluder_height_m: 0.015
      # Most cuts made in one region. [0 to 10]
      max_cuts: 2
      # Besides along the sides meeting at the deepest concave corner, a region is cut through that
      # corner along the axes of its rectangle (ragged borders turn the sides), when the two parts'
      # mean heights differ by this much: a line along the rectangle can also run through one box
      # with a notch (m). [0 to 0.1]
      min_axis_step_m: 0.002
      # A cut along an axis of the region's rectangle is also taken without that height step when a
      # side read at the corner runs within this angle of the axis (deg; a box's edge that a ragged
      # border turned a little), the part it cuts off has min_part_pixels and the colour image shows
      # a seam along it (min_seam_share): of the cuts that part an L of touching boxes into
      # rectangles, the shape alone cannot tell the one between them. 0 = never. [0 to 45]
      side_axis_deg: 6
      # Share of the samples along such a cut (every half grid pixel over the region) on which the
      # colour image shows a seam: a line darker than both its sides within 3.5 mm of the cut. [0 to
      # 1]
      min_seam_share: 0.4
      # Grey levels a seam along a cut is darker than both its sides, read 4.5 to 6 mm from the cut.
      # [1 to 255]
      min_seam_valley: 18
    # Regions of two levels (a thin box on a box) cut by height.
    step_split:
      # Cut a region in two by height where two levels fit it much better than one plane (a thin box
      # lying on a larger one, merged in a single noisy frame).
      enabled: true
      # The two levels are at least this far apart (m). [0.001 to 0.5]
      min_step_m: 0.012
      # And at least this many times the heights' RMS about their two levels: one level's noise
      # split in two gives 2.7, a leaning face's even slope 3.5, a 20 mm box on a box in a single
      # frame 4-6. [0 to 100]
      min_separation: 4.5
      # Each level holds at least this many depth pixels. [1 to 100000]
      min_part_px: 24
    # Regions on two planes (the top and a side of a leaning box) cut by normal.
    fold_split:
      # Cut a region in two where its normals fall in two groups well apart (the top and a side of a
      # leaning box, grown round their common edge).
      enabled: true
      # The two groups' mean normals, and the planes fitted to their parts' points, are at least
      # this far apart (deg): a leaning box's top and side are 90 apart; the halves of a small noisy
      # face may have normals that far apart, but their points lie on one plane. [5 to 90]
      min_angle_deg: 30
      # Each group's part holds at least this many depth pixels. [1 to 100000]
      min_part_px: 24
      # Regions with more depth pixels are the floor or a wall: not cut. [10 to 1e+06]
      max_region_px: 6000
    # Robust plane per face.
    plane_fit:
      # Refits after dropping outliers. [0 to 10]
      refits: 2
      # Residuals beyond this many RMS are outliers. [1 to 10]
      outlier_sigma: 2.5
      # Leave the region's border pixels out of the fit (ToF mixed pixels).
      skip_border: true
      # Fewest points for a plane. [3 to 100000]
      min_points: 8
      # Regions with more points than this (the bin floor; a 400 x 300 mm box top holds ~2800 at 1.2
      # m) are fitted on an even subsample of about this many, which fixes the plane as well and
      # keeps the floor from being the slowest fit. [100 to 1e+06]
      max_points: 6000
    # Face centre and long side from the RGB outline.
    outline:
      # Take the face centre and long side from the RGB outline when it agrees.
      use_rgb: true
      # Share of the region's labelled pixels that must carry the segment. [0 to 1]
      min_label_share: 0.5
      # The RGB and depth outlines must agree on length and width within this (m). [0 to 0.5]
      max_size_mismatch_m: 0.025
      # Region pixels farther from the plane than this many plane RMS (at least 3 mm) are left out
      # of the depth outline: the ramp of mixed pixels down a box side widens it and shifts its
      # centre (0 = keep all). [0 to 20]
      max_residual_rms: 3
      # Regions of more pixels than this (the bin floor; a 400 x 300 mm box top holds ~2800 at 1.2
      # m) are outlined from their border pixels only: an inner pixel lies inside them, and the
      # floor's 30k pixels made it the stage's slowest face. [100 to 1e+06]
      border_only_above_px: 6000
    # Faces cut along RGB seams (boxes of equal height side by side).
    seam_split:
      # Cut depth faces along RGB seams (boxes of equal height side by side).
      enabled: true
      # Grey levels a seam is darker than both its sides. [1 to 255]
      min_valley: 18
      # Or levels of one colour channel (B, G or R) a seam is darker or brighter than both its
      # sides: between two boxes pressed together the gap can show the floor, as bright as the boxes
      # but of another hue. A tape's or a print's edge differs from one side only. [1 to 255]
      min_colour_valley: 50
      # The seam's sides are sampled this far from it (m). [0.0005 to 0.05]
      valley_offset_m: 0.003
      # Share of the lines across the face on which the seam must be seen: print running over the
      # gap between two boxes (a dark patch, a label's edge) hides it from some lines. 0.6 cuts the
      # L left of a box's top around a box lying on its corner, along that box's edge; 0.5 cuts
      # single printed boxes. [0.1 to 1]
      min_span_share: 0.65
      # Each part of a cut face is at least this long (m). [0.005 to 1]
      min_part_m: 0.05
      # Most cuts on the way from a face to any one of its parts (each part of a cut is searched
      # again): the strongest seam is cut first, so a face over a grid of pressed boxes (four by
      # three in the adjacent sets) may need more cuts down to one box than the grid's halvings; 4
      # left 14 double faces over the adjacent sets that 6 cuts. [0 to 20]
      max_cuts: 6
      # A seam may cross the face's axes this obliquely: the axes of a face of several boxes come
      # from its depth outline and are a degree or two off (deg). [0 to 10]
      max_slope_deg: 3
      # Along each sample line, the strong grey changes (min_valley or more from one millimetre to
      # the next) within this distance either side of a seam candidate are counted (m). [0 to 0.1]
      pattern_window_m: 0.015
      # A seam candidate whose median line has more such changes than this lies in the bars of a
      # barcode or a print pattern, not in the gap between two boxes (which has a few: into the gap
      # and out of it), and is not cut. [0 to 1000]
      max_pattern_changes: 8
      # A seam candidate seen on at least this share of the lines across the face may have up to
      # full_span_changes strong changes near it: the seam between two printed boxes runs across the
      # whole face with the print of both boxes beside it, where a print line on one box stops short
      # of some lines. [0.1 to 1]
      full_span_share: 0.9
      # Most strong grey changes (median line) near a seam candidate seen on full_span_share of the
      # lines with changes on both sides of it beyond its own (the print of two boxes; the last bar
      # of a barcode or a print pattern has them on one side). The bars of a barcode have twenty and
      # more. [0 to 1000]
      full_span_changes: 12
      # A colour line (min_colour_valley) is a seam on a sample line only where the face's depth
      # points lie this far on both sides of it (m, about a ToF pixel; 0 = not checked): the edge of
      # a higher box lying over the face, its side seen as a band, has the face on one side only. [0
      # to 0.1]
      support_offset_m: 0.008
      # A colour line (min_colour_valley) whose grey is more than this many levels lighter than both
      # its sides is print (a white line, a light band's edge), not a seam: the gap between two
      # boxes is lit less than the tops beside it; seams between pressed boxes measured up to 12-18
      # lighter (the floor through the gap). 255 = not checked. [0 to 255]
      max_light_rise: 25
      # Once a face is cut, each cut between two parts is read again over their common side, end to
      # end (31 lines across it, the line's slope searched within max_slope_deg): seen (min_valley
      # or min_colour_valley within 2 mm) on fewer than this share of the lines and no darker than
      # recheck_dark_ratio, the cut was print and the parts are joined again. The gap between two
      # boxes runs along their whole common side (0.94-1.00 of the lines on most seams of the
      # simulated adjacent sets, down to 0.68 where print runs along it), print inside one box
      # rarely does (0.32-0.77): 0.8 stopped more print cuts on the sets it was measured on and lost
      # seams on unseen ones, 0.6 none. A joined cut is searched no more, and the face is cut again
      # without it: the seam it was taken for may run beside it. 0 = this rule off (with
      # recheck_light_share 0 as well, never joined). [0 to 1]
      recheck_share: 0.6
      # Each line's grey over the grey 4-10 mm to that line's darker side, the lines' median of it
      # at each distance, and its darkest within 1.5 mm of the cut: a gap between boxes is dark
      # (0.15-0.52 there), a print edge is not (0.79-1.2; both measured on the lines' median grey,
      # before each line was read over its own side). Black print running up to a seam on most of
      # its lines made that median grey as dark as the gap; over their own sides, the lines with a
      # light side still show the gap dark (0.98 before, 0.71 now, on fresh12 adjacent seed 1610). A
      # cut read above this ratio and on fewer than recheck_share of the lines is joined again. [0
      # to 10]
      recheck_dark_ratio: 0.6
      # A cut read again on fewer than this share of the lines is print too where it is lighter than
      # recheck_light_ratio of its darker side: a line of another hue over most of one box
      # (0.48-0.94 of the lines on the simulated cluttered sets' print cuts); the seams that light
      # showed on 0.87 and more, except two cut at a print line 20 mm and more beside the seam (cut
      # again without it, both are found). 0 = not checked. [0 to 1]
      recheck_light_share: 0.85
      # The darkness ratio (as for recheck_dark_ratio) above which a cut read on fewer than
      # recheck_light_share of the lines is print: the gap between pressed boxes darkens the line
      # between their rounded edges (0.1-0.7 on most seams, up to 0.82 below recheck_light_share), a
      # hue line hardly does (0.82-1.12 on the print cuts; 0.95 stopped one print cut fewer there).
      # [0 to 10]
      recheck_light_ratio: 0.9
    # Face rectangles snapped to the box edges in the RGB image, plane refitted inside.
    edge_fit:
      # Snap each face rectangle to the box edges in the RGB image and refit its plane.
      enabled: true
      # Each side is searched this far in and out of the depth rectangle (m). [0.001 to 0.1]
      search_m: 0.015
      # Sampling step across a side (m, about one RGB pixel). [0.0001 to 0.005]
      step_m: 0.0005
      # Spacing of the sample lines along a side (m). [0.0005 to 0.05]
      sample_spacing_m: 0.003
      # Largest turn of a side against the depth rectangle (deg). [0 to 20]
      max_slope_deg: 4
      # Colour change (sum over B, G, R across one step pair) counted at most this much per sample
      # line, so a short strong print mark does not beat a long edge. [1 to 765]
      strength_cap: 60
      # Share of a side's sample lines that must see a clear edge; else that side keeps its depth
      # position. [0 to 1]
      min_edge_share: 0.35
      # Depth points this far inside the snapped rectangle refit the plane (m). [0 to 0.05]
      inset_m: 0.01
      # Plane refit: residuals beyond this many RMS are dropped. [1 to 10]
      outlier_sigma: 2.5
      # Score lost per millimetre away from the depth rectangle, as a share of one clear edge sample
      # (prefers the nearer of two parallel edges). [0 to 10]
      distance_weight: 0.3
      # Seen from the camera, a box side shows as a band outside its top face; when the band
      # predicted from the face's height is wider than this, the strongest line may be its foot on
      # the floor (m). [0 to 0.1]
      min_side_band_m: 0.002
      # A parallel line inside that band, at least this strong compared with the strongest, is taken
      # as the top edge. [0 to 2]
      inner_edge_ratio: 0.5
      # The strongest line is the top edge itself, and no inner line is taken for it, when a
      # parallel line at least this strong (share of the strongest) lies 0.6 to 1.1 times the band's
      # width outside it: the band's foot. Without it a label edge a few millimetres inside a tall
      # box's top edge was taken, and narrow boxes came out 6 mm narrow. 0 = never checked. [0 to 2]
      foot_edge_ratio: 0.8
      # The face's surroundings are read this far outside its outline, to find higher surfaces
      # against it (m). [0 to 0.1]
      border_offset_m: 0.01
      # A surrounding point this far above the face's plane is a higher surface (m). [0.001 to 0.5]
      border_height_m: 0.015
      # A higher surface counts against the outline where it reaches to within this distance of the
      # point above the surrounding sample (m); farther away it only hides the sample in
      # perspective, as a tall box beside the face does along the ray (rise x the ray's slope, 40 mm
      # for a box 20 cm higher near the bin wall). 0.5 = every higher point counts. [0 to 0.5]
      border_reach_m: 0.02
      # A side of the outline with at least this share of its surroundings higher than the face is
      # one a higher surface may hide the face under; where the face's own level goes on past such a
      # side (within border_height_m), the face likely does (ranking.max_continued_m). [0 to 1]
      higher_side_share: 0.5
      # A box lies flat unless its points say otherwise: when the tilt between the refitted plane
      # and the bin floor is within this chi-square (2 dof, from the fit's own residuals), the face
      # takes the floor's normal. Most boxes lie flat, a small face's plane is uncertain by several
      # degrees, and mixed and multipath returns make the residuals understate it: 25 (a 5-sigma
      # tilt) rather than the 99.9 % point 13.8. 0 = always keep the measured normal. [0 to 100]
      floor_parallel_chi2: 25
      # The refit's points are cut in two along each side's direction (at a third, half and two
      # thirds) and a plane fitted to each part: where the two tilts differ by this chi-square (2
      # dof, from the parts' own residuals), the angle between them is the face's fold
      # (ranking.max_fold_deg). A region grown over a box's ridge (its top and its end face, each 45
      # deg) fits one level plane whose residuals the single-frame noise (~13 mm) hides; its halves
      # do not. 0 = never measured. [0 to 1000]
      fold_chi2: 300
      # A side moved further than this inside the depth rectangle must leave depth off the face's
      # plane behind it; where the depth there is still the face, the line was a tape or print edge
      # and the side is searched again within this of the depth rectangle (m, about a depth pixel).
      # 0 = never checked. [0 to 0.1]
      inward_check_m: 0.007
      # The median height of the depth between such a side and the depth rectangle within this of
      # the face's plane counts as the face going on (m). [0.0005 to 0.1]
      inward_tolerance_m: 0.006
      # A depth point inside the snapped rectangle this far above the face's plane belongs to
      # something lying on the face (a box whose own top the depth or the image lost, e.g. glossy),
      # one this far below shows through a hole in it: both are left out of the refit and counted in
      # the face's raised and sunken shares (m). About 2.25 times the ToF noise of a single frame
      # (13 mm at the bin at 1 % of range). [0.015 to 0.5]
      raised_height_m: 0.03
      # The raised height is at least this many times the frame's depth noise (read on the frame
      # itself), so that a noisier sensor's single frames do not make free faces look covered: at 2
      # % of range (22 mm at the bin) 30 mm is 1.3 sigma, and a tenth of a free face's pixels lay
      # beyond it, more than ranking.max_raised_share. 2.25 keeps 30 mm at 1 %; 0 = raised_height_m
      # alone. [0 to 10]
      raised_noise_sigmas: 2.25
      # When fewer than 3 sides snap, the dominant edge direction in the image around the face
      # (gradients modulo 90 deg) is compared with the rectangle's: this far off or more, the fit is
      # tried again with the rectangle turned to it, and kept when 3 or more sides snap. The depth
      # outline of a small, nearly square face (13 x 9 ToF pixels) can lie 20-30 deg off the box,
      # beyond the sides' own turn (max_slope_deg) (deg; 0 = never). [0 to 45]
      reorient_min_deg: 6
      # When 1 or 2 sides snap, search all four again from the rectangle they moved, and keep that
      # fit when 3 or more snap: a depth outline a centimetre or two too large (a low box in a noisy
      # frame) runs the other sides' sample lines partly off the box.
      refit_partial: true
      # The partial refit is tried only when the snapped sides moved the rectangle this much: its
      # centre's shift plus the changes of its length and width (m). A rectangle that hardly moved
      # is searched as before, at the cost of a second fit. [0 to 0.1]
      refit_min_move_m: 0.004
      # Side lines within this of where the camera sees the bin wall's foot on the face's plane are
      # not taken (m): floor against dark wall is a stronger edge than a box's end against the
      # floor, and lies on the side search of a box 10-20 mm from the wall. A box nearer the wall
      # hides the foot. 0 = taken. [0 to 0.02]
      wall_foot_band_m: 0.0015
      # Before the fit, a side moves in over the bands of depth inside it that lie well below the
      # face (raised_height_m, or its noise-scaled value), when at least this many of them do: a
      # rectangle cut from a region that took in a neighbour's corner can run 40 mm past its box's
      # end, over the floor, beyond the side search (search_m). One band is the mixed pixels of a
      # true edge. 0 = never. [0 to 16]
      sunken_end_bands: 2
      # Depth of one band for sunken_end_bands (m, about a ToF pixel). [0.001 to 0.05]
      end_band_m: 0.0065
      # A side moves in by at most this share of the face's extent across it (sunken_end_bands). [0
      # to 0.5]
      max_end_trim_share: 0.4
      # Before the fit, a side moves out over the bands of end_band_m outside it where the sensor
      # has no depth, when at least this many of them are such holes and the depth beyond them is
      # not the face's level: glossy film saturates the ToF over part of a top, and the region grown
      # from depth ends at the hole, up to 60 mm short of the box's end and beyond the side search
      # (search_m). The fit keeps the moved side only when it snaps at least three sides there. 0 =
      # never. [0 to 32]
      hole_end_bands: 2
      # A band outside a side is a hole where at least this share of its samples has no depth
      # (hole_end_bands). [0.05 to 1]
      hole_share: 0.5
      # A side moves out over holes by at most this much (m, hole_end_bands). [0 to 0.2]
      max_hole_extension_m: 0.08
      # Sides move out over holes only when at least this share of the depth inside the face is
      # holes too: the ToF loses a glossy top in specks as well as over its specular patch, and
      # beside a matte face a hole is another box's (hole_end_bands). [0 to 1]
      min_own_hole_share: 0.05
      # Only faces up to this long are turned: a longer face's depth outline spans enough pixels to
      # set its axis, and reading the image around a large face (the bin floor) costs milliseconds
      # (m). [0 to 2]
      reorient_max_length_m: 0.2
    # Faces of one level overlapping at an end strip: the larger cut back to the smaller one's side.
    overlap_trim:
      # Cut back a face that overlaps a smaller face of its level at an end strip to that face's
      # side, and fit it again: boxes of one height do not overlap, and a face snapped to the
      # image's edges on 3 or 4 sides ends at the seam.
      enabled: true
      # The smaller face's centre within this of the larger face's plane is on its level (m). [0.001
      # to 0.1]
      level_m: 0.015
      # The two faces' normals within this angle of each other, and their sides within it of
      # parallel or of right angles (deg). [0 to 45]
      max_turn_deg: 5
      # The smaller face reaches at least this far inside the larger one; less is the two
      # rectangles' edge noise (m). [0 to 0.2]
      min_overlap_m: 0.01
      # It reaches at most this share of the larger face's extent along the strip: deeper, the
      # larger face is not a box with a strip of its neighbour. [0 to 1]
      max_overlap_share: 0.45
      # The smaller face's far side lies at most this far inside the larger face's end, so that the
      # overlap is an end strip of the larger face (m). [0 to 0.1]
      end_tolerance_m: 0.006
      # The strip runs across at least this share of the larger face: a neighbour's end runs across
      # the whole of it, a fragment of the face itself (a label snapped as a face) across part of
      # it. [0 to 1]
      min_across_share: 0.7
  # 3D localization of the paper profile (PCL chain, HDBSCAN, RANSAC, Mean Shift).
  paper:
    # Voxel grid downsampling.
    voxel_grid:
      # Edge of a voxel grid cell (m). [0.0005 to 0.05]
      leaf_m: 0.004
    # Statistical outlier removal.
    outlier_removal:
      # Neighbours for each point's mean distance. [2 to 1000]
      mean_k: 20
      # Points farther than mean + this many standard deviations are removed. [0.1 to 10]
      stddev_mul: 1
    # Moving Least Squares resampling.
    mls:
      # Neighbourhood radius of the local surface fit (m). [0.002 to 0.2]
      search_radius_m: 0.03
      # Order of the local polynomial. [0 to 4]
      polynomial_order: 2
    # Difference of Normals edge removal.
    don:
      # Radius of the fine-scale normals (m). [0.002 to 0.2]
      small_radius_m: 0.015
      # Radius of the coarse-scale normals (m). [0.004 to 0.5]
      large_radius_m: 0.04
      # Points whose Difference of Normals is larger (edges and corners) are dropped. [0 to 2]
      max_magnitude: 0.25
    # HDBSCAN clustering of the flat points.
    hdbscan:
      # Smallest group of points that counts as a cluster. [2 to 100000]
      min_cluster_size: 30
      # Neighbours for the core distance; 0 uses min_cluster_size. [0 to 100000]
      min_samples: 3
      # Let the whole cloud be one cluster when nothing inside it is more stable.
      allow_single_cluster: true
      # eom: the most stable clusters (excess of mass); leaf: the leaves of the cluster tree. [one
      # of: eom, leaf]
      cluster_selection_method: "eom"
    # Iterative RANSAC planes per cluster.
    ransac:
      # Inlier distance from the plane (m). [0.0002 to 0.1]
      distance_m: 0.01
      # RANSAC iterations per plane. [1 to 100000]
      max_iterations: 200
      # Stop extracting planes when fewer points than this share of the cluster remain. [0 to 1]
      stop_remaining_share: 0.1
      # Fewest inliers a plane needs. [3 to 100000]
      min_inliers: 30
      # Most planes taken from one cluster. [1 to 100]
      max_planes: 6
    # Grouping of parallel, overlapping planes.
    plane_merge:
      # Largest angle between merged planes (deg). [0 to 45]
      max_angle_deg: 5
      # Largest perpendicular distance between merged planes (m). [0 to 0.1]
      max_offset_m: 0.006
      # Largest distance between merged plane centroids (m). [0 to 2]
      max_centroid_distance_m: 0.15
    # Mean Shift centroid of the face.
    mean_shift:
      # Kernel radius (flat) or sigma (gaussian) in metres. [0.0005 to 1]
      bandwidth_m: 0.08
      # Kernel shape. [one of: flat, gaussian]
      kernel: "gaussian"
      # Iterations before giving up. [1 to 10000]
      max_iterations: 100
      # Converged when a step is shorter than this (m). [1e-09 to 0.01]
      tolerance_m: 1e-05
    # Segments with fewer fused depth points are skipped. [3 to 100000]
    min_segment_points: 30
  # Pick filters and ranking, shared by both profiles.
  ranking:
    # Suction cup lip diameter (m). [0.005 to 0.3]
    cup_diameter_m: 0.04
    # The cup sits at least this far inside the face's edges (m): faces narrower than the cup and
    # twice this are not offered. The pick's centre is off by ~1.5 mm; a measured width is off by
    # about 1 mm, so at 5 mm half the boxes exactly 50 mm wide (the simulator's narrowest) were
    # refused by chance, and at 4 mm a 54 mm box whose side the edge fit put on a tape line 7 mm
    # inside it (47 mm). [0 to 0.1]
    cup_margin_m: 0.003
    # The cup stays at least this far from the bin walls (m). [0 to 0.2]
    wall_clearance_m: 0.01
    # Steepest face normal, from vertical, that is offered (deg). [0 to 90]
    max_tilt_deg: 35
    # Free faces tilted less than this from level are offered before steeper ones, whatever their
    # height: a leaning box's face is often a part of its top (the rest lost at its lower edge) and
    # its normal is the least certain; 0 = height alone decides (deg). [0 to 90]
    level_first_deg: 15
    # Faces lower than this above the bin floor are the floor (m). [0 to 0.5]
    min_box_height_m: 0.01
    # Planes longer than this are not a box face (m). [0.05 to 5]
    max_face_size_m: 0.7
    # A face this far above another face's plane and over it rests on it (m). [0.002 to 0.5]
    stack_threshold_m: 0.015
    # Points of a higher face over a face that make it covered. [1 to 10000]
    min_cover_points: 6
    # Faces within this height are equally high and confidence decides (m). [0 to 0.5]
    height_tolerance_m: 0.01
    # Also list faces that something rests on, after the free ones (never offered first).
    include_covered: false
    # A face reaching farther than this beyond the bin's inner walls is not a box in the bin (m). [0
    # to 0.5]
    outside_tolerance_m: 0.015
    # Share of the face's point density that must be measured under the cup (rings, L-shapes fail).
    # [0 to 1]
    min_cup_support: 0.5
    # A face with fewer depth points is noise or a piece of wall, not a box: it is not counted in
    # boxes_seen (so an emptied bin answers EMPTY). [0 to 100000]
    min_box_points: 30
    # A face whose two parts lie on planes this far apart (deg; measured by the edge fit,
    # perception.fast.edge_fit.fold_chi2) spans two faces of one box, such as the top and end face
    # of a box standing on an edge, and its one plane is neither: it is not offered. 90 = never
    # refused. [0 to 90]
    max_fold_deg: 20
    # A face with more than this share of its outline against a higher surface may be partly hidden
    # or have a box on it: offered only when no other face is (1 = off). [0 to 1]
    max_higher_border: 0.25
    # A face whose top may go on under higher surfaces on the sensor's side of it (as far as their
    # height times the ray's slope: the band they hide if the face reaches to them) by more than
    # this share of itself is likely less than the 90 % of a top that counts as visible: offered
    # only when no other face is (1 = off). Free tops beside taller boxes measured up to 0.18 (a gap
    # between them is counted as hidden); visible parts of boxes beside or under taller ones
    # 0.25-0.34. [0 to 1]
    max_hidden_share: 0.22
    # A face whose own level goes on past its outline for more than this length (m) on a side mostly
    # against higher surfaces (edge_fit.higher_side_share), with more than continued_border of its
    # outline against them, likely goes on under them: the visible part of a box under another one,
    # cut by the upper box's side across its top. Offered only when no other face is, like a partly
    # hidden one (1 = off). Free tops measured at most one 5 mm sample there. [0 to 1]
    max_continued_m: 0.008
    # The share of the outline against higher surfaces above which max_continued_m applies. Visible
    # parts of boxes under others measured 0.18-0.24; free tops reaching past a side against a
    # leaning box's face (tilted scenes) 0.19-0.24 too. [0 to 1]
    continued_border: 0.18
    # A face whose own level goes on past a side mostly against higher surfaces for more than this
    # length (m), whatever share of its outline is against them, likely goes on under them too
    # (verdict continues_under; 1 = off). Free tops measured up to 15 mm there, parts of boxes under
    # others up to 34 mm. [0 to 1]
    continued_alone_m: 0.016
    # A face tilted at least level_first_deg that rises towards a lower face and has points above
    # that face's plane within this distance of its outline leans on its box: the lower face is
    # covered. The lower face's outline stops where the leaning box hides it, short of the box's
    # edge it rests on (m; 0 = off). [0 to 0.2]
    lean_reach_m: 0.025
    # A face with more than this share of the depth points inside it well above its plane
    # (perception.fast.edge_fit.raised_height_m) carries something, even where no face was found for
    # it: covered (1 = off). ToF noise alone puts well under 1 % there. [0 to 1]
    max_raised_share: 0.08
    # A face whose outline was found in the image and with at most this share of its depth points
    # well below its plane is not refused as hollow where depth is missing under the cup: nothing
    # deeper shows through, the depth was lost (a glossy face saturates the ToF at its centre). 0 =
    # always refuse. [0 to 1]
    max_sunken_share: 0.03
    # Two faces offered at one level (within stack_threshold_m of each other's plane) whose
    # rectangles share more than this share of the smaller one cannot both be boxes: boxes of one
    # height do not overlap. One outline took in part of a neighbour, or two regions of one top were
    # outlined apart; which is right is not known, so both are offered only when no other face is
    # (verdict overlapping; 1 = off). [0 to 1]
    max_overlap: 0.3
    # With no face counted in boxes_seen, depth points this high above the bin floor and 20 mm or
    # more inside its walls still show something in the bin (m): a box leaning on a wall can break
    # into fragments and strips that read as noise or wall in one capture and as faces in the next,
    # and the captures' vote answered EMPTY with two such boxes in the bin (tilted seed 10). 30 mm
    # is 2.3 times a single frame's noise at 1 % of range, before smoothing. [0.005 to 0.5]
    seen_height_m: 0.03
    # How many such depth points make boxes_seen 1 when no face counts (0 = faces only). A 30 x 30
    # mm top is about 20 pixels at the bin. [0 to 100000]
    min_seen_px: 40

# The pick / rescan loop, the barcode zone and the handoff log.
cell:
  # Time allowed for one paired RGB + depth capture. [0.05 to 60]
  capture_timeout_s: 3
  # Wait before capturing again after a sensor fault. [0 to 60]
  sensor_retry_s: 1
  # A place where picks failed this many times is set aside and the next box is offered. [1 to 100]
  max_failures_per_place: 3
  # Two picks closer than this count as the same place. [1 to 500]
  place_radius_mm: 30
  # Retry-after the robot is told with WAIT. [10 to 10000]
  wait_retry_ms: 200
  # After EMPTY or NO_PICK has stood this long, the next GET_PICK starts a new capture: the robot,
  # asking again and again, idles out of the cameras' view, and the bin may have been refilled or
  # helped; 0: look again only at the next CLEAR_OF_VIEW. [0 to 3600]
  relook_s: 10
  # A detection with nothing to offer is checked by this many fresh captures (the robot is still out
  # of view) before EMPTY or NO_PICK is answered: one bad frame must not stop the robot with boxes
  # in the bin; the captures then vote between EMPTY and NO_PICK. A relook after the answer stood is
  # not checked again (a CLEAR_OF_VIEW is). A replay, or emulated devices serving a recording, take
  # none: each capture would play the next recorded frame. [0 to 10]
  confirm_captures: 2
  # Virtual cell only (sensors.source = sim): address of the world's vacuum line service, which
  # binpick-robot-sim --vacuum asks whether a pose holds a box (docs/rapid.md).
  vacuum_host: "127.0.0.1"
  # Virtual cell only: port of the vacuum line service; 0 picks a free one. [0 to 65535]
  vacuum_port: 5101
  # Virtual cell only: JSON file holding the boxes left in the bin, rewritten after every pick and
  # read at start, so that the simulated bin survives a daemon restart as a real one would; empty: a
  # new scene at every start.
  virtual_world_file: ""
  # Folder where every missed or dropped pick leaves the frame set its pose was detected in and that
  # detection: one recording (recording-format.md) per daemon run, named by its UTC start, a frame
  # per failure (frame.yaml notes: pick id, outcome, offered pose) and detections/<frame>.json;
  # replay it with binpick-detect --explain. Written on a thread of its own; a write error is
  # logged, never stops the cell. Empty: nothing kept.
  failed_pick_dir: ""
  # The handoff log.
  handoff:
    # Folder of handoff.jsonl, its rotated files and the outstanding-pick record.
    directory: "/var/lib/binpick"
    # Rotate handoff.jsonl when it grows past this size (MiB). [0.001 to 4096]
    rotate_megabytes: 16
    # Rotated files kept (handoff.jsonl.1 is the newest). [1 to 1000]
    keep_files: 8
  # The barcode zone.
  barcode:
    # How the box is identified: image (ZBar decodes an image of the barcode-zone camera or the
    # simulator), scanner (a fixed-mount scanner on TCP sending each code as a line) or none (every
    # box to reject). [one of: image, scanner, none]
    reader: "image"
    # Address of the fixed-mount scanner (reader: scanner).
    scanner_host: "127.0.0.1"
    # TCP port of the scanner. [1 to 65535]
    scanner_port: 23
    # Command sent (followed by CR LF) to trigger a read; empty when the scanner triggers itself.
    trigger_command: ""
    # Time allowed for one read attempt. [0.01 to 60]
    read_timeout_s: 1
    # Further read attempts after a no-read before the box goes to reject. [0 to 20]
    retries: 2
    # Which codes are accepted.
    rule:
      # Codes sent to the outfeed: any_ean13 (a valid EAN-13 check digit), any (any code read),
      # regex (matches `pattern` whole) or list (one of `expected_codes`). Everything else goes to
      # reject. [one of: any_ean13, any, regex, list]
      accept: "any_ean13"
      # Regular expression (ECMAScript) for accept: regex.
      pattern: ""
      # Codes allowed for accept: list.
      expected_codes: []

# The virtual cell: scene, sensor models and pick judge (sensors.source = sim).
sim:
  # What is in the bin.
  scene:
    # Scene: single, adjacent (same size, 0-3 mm gaps), stacked (small on large), tilted (leaning
    # 10-45 deg on a neighbour or a wall), cluttered (2-3 layers) or plate (the verification plate).
    # [one of: single, adjacent, stacked, tilted, cluttered, plate]
    arrangement: "cluttered"
    # Number of boxes; a full bin may take fewer. [1 to 25]
    boxes: 10
    # Seed of the scene and of the sensor noise. [at least 0]
    seed: 1
    # Box surfaces: none (plain cardboard), minimal (label, tape), high (dense print), glossy
    # (shrink-wrap) or mixed. [one of: none, minimal, high, glossy, mixed]
    surface: "mixed"
    # Print an EAN-13 or Code 128 barcode on the top and one side of each box.
    barcodes: true
    # Narrow bar width of printed barcodes (mm). [0.2 to 3]
    barcode_module_mm: 0.75
    # Smallest box: length, width, height (mm). [3 values]
    min_box_mm: [75, 50, 20]
    # Largest box: length, width, height (mm). [3 values]
    max_box_mm: [400, 300, 200]
    # Cluttered scenes: layers of boxes at most. [1 to 3]
    max_layers: 3
    # Static friction coefficient that must hold a leaning box. [0.1 to 1.5]
    friction: 0.5
    # Tilt of the verification plate about x and y (deg). [0 to 45]
    plate_tilt_deg: 20
    # Plate orientation 0..8 (3x3 tilts about x and y); -1 follows the seed. [-1 to 8]
    plate_orientation: -1
    # Lay a ChArUco calibration board (DICT_5X5_100) on the bin floor.
    charuco: false
    # ChArUco squares along x. [3 to 20]
    charuco_squares_x: 7
    # ChArUco squares along y. [3 to 20]
    charuco_squares_y: 5
    # ChArUco square edge (mm). [5 to 200]
    charuco_square_mm: 40
    # ChArUco marker edge (mm), smaller than a square. [3 to 190]
    charuco_marker_mm: 30
  # The bin, the sensors' poses and optics.
  rig:
    # Centre of the bin's inner floor in the robot base frame (m). [3 values]
    bin_floor_in_base_m: [0.55, 0, -0.15]
    # Bin x axis against base x (deg). [-180 to 180]
    bin_yaw_deg: 0
    # Inner length, width and wall height of the bin (m). [3 values]
    bin_size_m: [0.6, 0.4, 0.25]
    # Optical centres above the bin floor (m). [0.5 to 3]
    camera_height_m: 1.2
    # RGB camera offset from the point above the bin centre, along bin x, y (m). [2 values]
    rgb_offset_m: [0.035, 0]
    # ToF sensor offset from the point above the bin centre, along bin x, y (m). [2 values]
    tof_offset_m: [-0.035, 0]
    # Colour image width (px). [64 to 8192]
    rgb_width: 2048
    # Colour image height (px). [48 to 8192]
    rgb_height: 1536
    # Colour camera horizontal field of view (deg). [10 to 120]
    rgb_hfov_deg: 42
    # Colour lens distortion k1, k2, p1, p2, k3 (OpenCV). [5 values]
    rgb_dist: [-0.06, 0.02, 0.0004, -0.0003, 0]
    # ToF image width (px). [16 to 2048]
    tof_width: 224
    # ToF image height (px). [16 to 2048]
    tof_height: 172
    # ToF horizontal field of view (deg). [10 to 120]
    tof_hfov_deg: 62
    # ToF vertical field of view (deg). [10 to 120]
    tof_vfov_deg: 45
    # ToF lens distortion k1, k2, p1, p2, k3 (OpenCV). [5 values]
    tof_dist: [0.04, -0.02, 0, 0, 0]
  # ToF depth measurement model.
  tof:
    # Depth noise (1 sigma) on an albedo-0.5 target at 1 m, in % of distance; grows as
    # 1/sqrt(amplitude). pmd pico flexx datasheet: <= 1 %. [0 to 10]
    noise_percent_at_1m: 1
    # Depth noise floor (mm). [0 to 50]
    noise_floor_mm: 1
    # Relative amplitude below which a pixel is invalid (0). [0 to 1]
    min_amplitude: 0.06
    # Relative amplitude above which a pixel saturates (0). [0.1 to 100]
    saturation_amplitude: 1.6
    # Share of pixels lost at random. [0 to 1]
    random_dropout: 0.002
    # Share of pixels lost on glossy surfaces. [0 to 1]
    glossy_dropout: 0.15
    # Sub-rays per pixel side (mixed returns = flying pixels). [1 to 6]
    supersampling: 3
    # Multipath range bias at a bin wall (mm); 0 disables. [0 to 50]
    multipath_mm: 4
    # Decay length of the multipath bias (m). [0.001 to 0.5]
    multipath_range_m: 0.05
    # amplitude.png counts of the reference target. [1 to 60000]
    amplitude_counts: 1000
    # Constant range offset (mm). [-50 to 50]
    bias_mm: 0
  # Colour image formation.
  rgb:
    # Diffuse room light (share of exposure). [0 to 2]
    ambient: 0.35
    # Light at the camera (Lambertian). [0 to 2]
    ring_light: 0.65
    # Overall gain. [0.05 to 5]
    exposure: 1
    # Read noise (8-bit counts, 1 sigma). [0 to 50]
    read_noise: 1.5
    # Shot noise variance per count of signal. [0 to 5]
    shot_noise: 0.06
    # Optical blur (px, Gaussian sigma); 0 disables. [0 to 5]
    blur_sigma_px: 0.6
    # Mosaic (BG) and demosaic the image as a GigE camera delivers it.
    bayer: false
    # Brightness lost at the corners (0..1). [0 to 0.9]
    vignetting: 0.15
    # Radius of the boxes' edges: a carton's board folds round, not sharp, so its surface turns away
    # from the light over the last millimetres to each edge and every edge shades darker; two boxes
    # pressed together show a dark line between them even without a gap. Only the colour image: the
    # ToF's 6.5 mm pixels keep sharp edges. 0 = sharp. [0 to 10]
    edge_round_mm: 2
  # Pick success criteria, from ground truth.
  judge:
    # Suction cup diameter (mm); the cup must sit fully on the top face. [5 to 200]
    cup_diameter_mm: 30
    # Largest angle between tool z and the face's inward normal (deg). [0 to 45]
    max_tilt_deg: 10
    # Gripper compliance: allowed height error (mm). [0 to 50]
    compliance_mm: 5
    # Share of the top face that must be visible from above. [0 to 1]
    min_visible_fraction: 0
  # Error injected into the reported calibration.
  calibration_error:
    # Hand-eye translation error (mm). [0 to 100]
    translation_mm: 0
    # Hand-eye rotation error (deg). [0 to 20]
    rotation_deg: 0
    # Depth-to-RGB translation error (mm). [0 to 100]
    rgb_translation_mm: 0
    # Focal length error of both cameras (%). [0 to 20]
    focal_percent: 0
    # Seed of the error's directions. [at least 0]
    seed: 7
