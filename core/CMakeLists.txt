# calib::core — everything that knows no specific calibration problem. One library per
# folder, so a change in one part rebuilds and relinks only what uses it; calib::core is all
# of them.
calib_add_library(NAME core_geometry
  SRCS geometry/nearest_neighbors.cc geometry/planar_board.cc geometry/point_cloud.cc
       geometry/rigid3.cc geometry/transform_buffer.cc
  LINK_LIBS Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
# glog for planar_board.cc's CHECKs.
target_link_libraries(calib_core_geometry PRIVATE glog::glog)

# Numbers as text (core/report/number_format.h), header only: core_io, core_detect,
# core_synthetic and the report writers all print numbers, and core_io must not link the
# report writers (nor they core_io, which brings yaml-cpp and OpenCV).
add_library(calib_core_number_format INTERFACE)
calib_export_library(core_number_format)

calib_add_library(NAME core_camera
  SRCS camera/camera_model.cc
  LINK_LIBS Eigen3::Eigen Ceres::ceres glog::glog)

calib_add_library(NAME core_optim
  SRCS optim/covariance.cc optim/loss.cc optim/robust_scale.cc optim/solve.cc optim/staged_solve.cc
  LINK_LIBS calib::core_geometry Ceres::ceres glog::glog)

# solvers/decompositions.cc instantiates the dense decompositions several libraries use
# once (core/solvers/decompositions.h), so they are not compiled again in every user.
calib_add_library(NAME core_solvers
  SRCS solvers/decompositions.cc solvers/hand_eye.cc solvers/homography.cc solvers/pnp.cc
       solvers/umeyama.cc solvers/zhang.cc
  LINK_LIBS calib::core_geometry calib::core_camera glog::glog opencv_core opencv_calib3d)

calib_add_library(NAME core_io
  SRCS io/atomic_file.cc io/bag.cc io/camera_file.cc io/camera_yaml.cc io/corners_io.cc io/ply_io.cc io/point_cloud_io.cc io/point_pairs_io.cc
       io/ros_archive.cc io/tar_archive.cc
       io/frame_list.cc io/image_file.cc io/input_files.cc io/lab_text.cc io/station_poses_io.cc io/temporary_files.cc io/text_cloud_io.cc io/text_parsing.cc io/transform_yaml.cc io/yaml_text.cc
       io/stamp_sync.cc
  LINK_LIBS calib::core_geometry calib::core_camera calib::core_number_format glog::glog yaml-cpp opencv_core
            opencv_imgcodecs)
# zlib for the gzip of tar archives (io/tar_archive.cc: ROS camera_calibration's archive).
find_package(ZLIB REQUIRED)
target_link_libraries(calib_core_io PRIVATE ZLIB::ZLIB)

# Bags (core/io/bag.h): calib::bag is ros/bag_reader.cc over librosbag where calib is built
# with ROS (ros/CMakeLists.txt), and this stub, which says calib was built without ROS,
# elsewhere. The apps link calib::bag either way.
if(NOT CALIB_HAVE_ROS)
  calib_add_library(NAME bag SRCS io/bag_unavailable.cc LINK_LIBS calib::core_io)
endif()

calib_add_library(NAME core_detect
  SRCS detect/board.cc detect/charuco.cc detect/chessboard.cc detect/frame_selection.cc detect/thermal.cc
  LINK_LIBS calib::core_io calib::core_solvers Eigen3::Eigen glog::glog opencv_core
            opencv_imgproc opencv_calib3d opencv_aruco)
# core_optim for Median (robust_scale.h): thermal.cc's reference contrast.
target_link_libraries(calib_core_detect PRIVATE calib::core_optim)

# core_optim for MedianAveraged (robust_scale.h), the median of a residual column.
calib_add_library(NAME core_report
  SRCS report/html_writer.cc report/json_writer.cc report/text_writer.cc
  LINK_LIBS calib::core_number_format Eigen3::Eigen glog::glog nlohmann_json::nlohmann_json)
target_link_libraries(calib_core_report PRIVATE calib::core_optim)

# PNG pictures of reports, drawn with OpenCV (kept apart so the text/JSON/HTML writers need no
# OpenCV).
calib_add_library(NAME core_plots
  SRCS report/plot_2d.cc report/plot_canvas.cc report/plot_clouds.cc report/plot_frames3d.cc
       report/plot_histogram.cc
  LINK_LIBS calib::core_geometry Eigen3::Eigen glog::glog opencv_core opencv_imgproc opencv_imgcodecs)

# Rendering and encoding a report's pictures over threads (deterministic: the
# same bytes whatever the thread count).
calib_add_library(NAME core_report_images
  SRCS report/parallel_images.cc
  LINK_LIBS Eigen3::Eigen glog::glog Threads::Threads opencv_core opencv_imgcodecs)

calib_add_library(NAME core_synthetic
  SRCS synthetic/board_images.cc synthetic/clouds.cc synthetic/point_pairs.cc synthetic/robot_motions.cc synthetic/thermal_frames.cc
  LINK_LIBS calib::core_io calib::core_geometry calib::core_camera opencv_core opencv_imgproc)

add_library(calib_core INTERFACE)
calib_export_library(core)
target_link_libraries(calib_core INTERFACE
  calib::core_number_format calib::core_geometry calib::core_camera calib::core_optim calib::core_solvers
  calib::core_io calib::core_detect
  calib::core_report calib::core_plots calib::core_synthetic
  calib::core_report_images)
