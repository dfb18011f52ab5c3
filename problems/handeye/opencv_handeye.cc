#include "problems/handeye/opencv_handeye.h"

#include "problems/handeye/handeye.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <chrono>
#include <cmath>
#include <utility>

namespace calib::handeye {
namespace {

void ToCv(const Rigid3& pose, cv::Mat* r, cv::Mat* t) {
  const Eigen::Matrix3d rotation = pose.rotation.toRotationMatrix();
  const Eigen::Vector3d translation = pose.translation;
  cv::eigen2cv(rotation, *r);
  cv::eigen2cv(translation, *t);
}

}  // namespace

std::vector<Estimate> OpenCvHandEye(HandEyeSetup setup,
                                    const std::vector<Rigid3>& a,
                                    const std::vector<Rigid3>& b) {
  std::vector<cv::Mat> r_g2b, t_g2b, r_t2c, t_t2c;
  for (size_t i = 0; i < a.size(); ++i) {
    // Fresh matrices each time: eigen2cv writes into an existing buffer.
    cv::Mat r_robot, t_robot, r_camera, t_camera;
    ToCv(setup == HandEyeSetup::kEyeInHand ? a[i] : a[i].Inverse(),
         &r_robot,
         &t_robot);
    ToCv(b[i], &r_camera, &t_camera);
    r_g2b.push_back(r_robot);
    t_g2b.push_back(t_robot);
    r_t2c.push_back(r_camera);
    t_t2c.push_back(t_camera);
  }
  const std::pair<cv::HandEyeCalibrationMethod, const char*> methods[] = {
      {cv::CALIB_HAND_EYE_TSAI, "opencv_tsai"},
      {cv::CALIB_HAND_EYE_PARK, "opencv_park"},
      {cv::CALIB_HAND_EYE_HORAUD, "opencv_horaud"},
      {cv::CALIB_HAND_EYE_ANDREFF, "opencv_andreff"},
      {cv::CALIB_HAND_EYE_DANIILIDIS, "opencv_daniilidis"}};
  std::vector<Rigid3> c(a.size());
  for (size_t i = 0; i < a.size(); ++i) c[i] = StationC(setup, b[i]);
  std::vector<Estimate> out;
  for (const auto& [method, name] : methods) {
    Estimate e;
    e.name = name;
    const auto start = std::chrono::steady_clock::now();
    try {
      cv::Mat r, t;
      cv::calibrateHandEye(r_g2b, t_g2b, r_t2c, t_t2c, r, t, method);
      Eigen::Matrix3d rotation;
      Eigen::Vector3d translation;
      cv::cv2eigen(r, rotation);
      cv::cv2eigen(t, translation);
      const Rigid3 result(Eigen::Quaterniond(NearestRotation(rotation)),
                          translation);
      e.ok = rotation.allFinite() && translation.allFinite();
      if (!e.ok) e.message = "OpenCV returned non-finite values";
      // eye_in_hand: OpenCV's cam2gripper is X; eye_to_hand: cam2base is Y.
      if (setup == HandEyeSetup::kEyeInHand) {
        e.x = result;
      } else {
        e.y = result;
      }
    } catch (const cv::Exception& ex) {
      e.message = ex.what();
    }
    e.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    if (e.ok) {
      if (setup == HandEyeSetup::kEyeInHand) {
        e.y = SolveYGivenX(a, c, e.x);
      } else {
        // Y known: X = mean of A_i^-1 Y C_i, i.e. Y-given-X on the inverted
        // relation C_i^-1 Y^-1 ... solved the same way with roles swapped:
        // A_i X = Y C_i  <=>  A_i^-1 Y = X C_i^-1.
        std::vector<Rigid3> a_inv(a.size()), c_inv(a.size());
        for (size_t i = 0; i < a.size(); ++i) {
          a_inv[i] = a[i].Inverse();
          c_inv[i] = c[i].Inverse();
        }
        e.x = SolveYGivenX(a_inv, c_inv, e.y);
      }
      FillStationErrors(setup, a, b, &e);
    }
    out.push_back(e);
  }
  return out;
}

}  // namespace calib::handeye
