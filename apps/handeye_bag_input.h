#pragma once
// calib_handeye --bag: hand-eye stations from a recorded bag (docs/handeye.md,
// docs/ros.md): the robot pose from /tf and /tf_static at each image's stamp,
// the images taken while the arm stood still (one per stop), and the camera
// from a camera_info topic or an intrinsics file.
#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/io/bag.h"
#include "core/report/report.h"
#include "problems/handeye/handeye_images.h"
#include "problems/handeye/still_stations.h"

#include <string>
#include <vector>

namespace calib {

// The stations of board images (--images or --bag) and the camera that took
// them.
struct ImageStations {
  handeye::ImageStations stations;
  CameraSpec camera;
  // --bag: the stamp of each station's image (s), and the still rule's
  // verdicts on every image of the topic.
  std::vector<double> stamps_s;
  handeye::StillStations still;
};

// What --bag reads, from the flags.
struct BagStationsRequest {
  std::string bag_path;
  std::string image_topic;
  std::string camera_info_topic;  // or intrinsics_path
  std::string intrinsics_path;
  std::string base_frame;
  std::string gripper_frame;
  BoardSpec board;
  std::string board_text;  // --board as given, for messages
  handeye::StillOptions still;
  // The longest gap between two tf samples a lookup interpolates across (s).
  double max_tf_gap_s = 0.5;
};

// Reads the stations of `bag` (ReadBagStations without opening the file): the
// intrinsics, the image stamps, the tf data, the still stations (listed by
// stamp on stderr), then board detection and PnP on the stations' images
// (handeye::ImageStationsFromSource). Returns an exit status, the failure
// printed: 1 for a missing topic (with the bag's topics), a frame missing from
// tf (naming the bag, the frame and the stamp), no still station (how many
// images, how many moving), a board found in too few stations; 2 for an
// intrinsics file that is not one.
int ReadBagStationsFrom(Bag* bag,
                        const BagStationsRequest& request,
                        ImageStations* out);

// Opens request.bag_path (exit 1 when it is not a readable bag) and reads its
// stations with ReadBagStationsFrom.
int ReadBagStations(const BagStationsRequest& request, ImageStations* out);

// The report's note on the bag's stations: each station's image by stamp, and
// how many images were moving or outside the tf data.
void AddBagStationsReport(const ImageStations& stations, Report* report);

}  // namespace calib
