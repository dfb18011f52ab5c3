#!/usr/bin/python3
"""calib_camera's archives and ROS camera_calibration's, each read by the other.

Usage: calib_camera_ros_archive_test.py CALIB_CAMERA CALIB_SYNTH

1. calib_camera --tarfile_out on 6 calib_synth views; the archive is read by
   ROS's own Python code: tarfile as camera_calibration opens it, its
   image_from_archive for every left-NNNN.png, camera_calibration_parsers'
   readCalibration for ost.yaml and for ost.txt (ROS's INI reader, which picks
   the format by the extension: the text is read as ost.ini), and
   MonoCalibrator.do_tarfile_calibration, which calibrates from it.
2. The archive ROS's do_tarfile_save writes (with that calibration) is read by
   calib_camera --tarfile: its ost.yaml and ost.txt are read and compared.

Exits 77 (skipped, with a message) when python3-camera-calibration or
python3-camera-calibration-parsers (or their numpy / OpenCV) is missing.
"""

import os
import subprocess
import sys
import tarfile
import tempfile

SKIP = 77

try:
    import camera_calibration_parsers
    from camera_calibration.calibrator import (ChessboardInfo, MonoCalibrator,
                                               image_from_archive)
except ImportError as e:  # the Debian package declares no Python dependencies
    print("skipped: ROS camera_calibration's Python modules cannot be imported "
          "(%s); scripts/install-deps installs python3-camera-calibration, "
          "python3-camera-calibration-parsers, python3-numpy, python3-opencv, "
          "python3-cv-bridge and python3-image-geometry" % e)
    sys.exit(SKIP)

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAILED: " + what)


def run(args):
    result = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            universal_newlines=True)
    if result.returncode != 0:
        print(result.stdout)
        print(result.stderr)
        sys.exit("%s failed with status %d" % (args[0], result.returncode))
    return result


def read_calibration(path):
    parsed = camera_calibration_parsers.readCalibration(path)
    if parsed is None:
        sys.exit("camera_calibration_parsers cannot read %s" % path)
    return parsed  # (camera_name, sensor_msgs CameraInfo)


def close(a, b, tolerance):
    return len(a) == len(b) and all(abs(x - y) <= tolerance for x, y in zip(a, b))


def main():
    calib_camera, calib_synth = sys.argv[1], sys.argv[2]
    board = ChessboardInfo("chessboard", 9, 6, 0.025)
    with tempfile.TemporaryDirectory(prefix="calib_ros_archive_") as tmp:
        views = os.path.join(tmp, "views")
        run([calib_synth, "--kind=board_images", "--num_views=6", "--seed=5",
             "--out_dir=" + views])
        archive = os.path.join(tmp, "calibrationdata.tar.gz")
        out = os.path.join(tmp, "out")
        run([calib_camera, "--images=" + views, "--board=chessboard:9x6:0.025",
             "--threads=1", "--max_view_pictures=0", "--out_dir=" + out,
             "--tarfile_out=" + archive])

        # 1. ROS reads calib's archive.
        with tarfile.open(archive, "r") as tf:  # as do_tarfile_calibration
            names = tf.getnames()
            expected = ["left-%04d.png" % i for i in range(6)] + ["ost.yaml", "ost.txt"]
            check(names == expected, "member names %s" % names)
            for member in tf.getmembers():
                check(member.isreg() and member.mode == 0o644 and
                      member.uname == "calibrator" and member.uid == 0,
                      "member %s: a 0644 file of calibrator" % member.name)
            for name in names[:6]:
                image = image_from_archive(tf, name)
                check(image is not None and image.shape == (480, 640, 3),
                      "%s decodes as a 640x480 image" % name)
            tf.extractall(os.path.join(tmp, "x"))
        x = os.path.join(tmp, "x")
        os.rename(os.path.join(x, "ost.txt"), os.path.join(x, "ost.ini"))
        ours_name, ours = read_calibration(os.path.join(out, "ost.yaml"))
        yaml_name, yaml = read_calibration(os.path.join(x, "ost.yaml"))
        ini_name, ini = read_calibration(os.path.join(x, "ost.ini"))
        check(yaml_name == "camera" and ini_name == "camera",
              "camera names %s, %s" % (yaml_name, ini_name))
        for info, what in ((yaml, "ost.yaml"), (ini, "ost.txt")):
            check(info.width == 640 and info.height == 480, what + ": 640x480")
            check(info.distortion_model == "plumb_bob", what + ": plumb_bob")
        check(list(yaml.K) == list(ours.K) and list(yaml.D) == list(ours.D) and
              list(yaml.P) == list(ours.P), "the archive's ost.yaml is --out_dir's")
        # ost.txt has ROS's 6 decimals ("%8f").
        for field in ("K", "D", "R", "P"):
            check(close(getattr(ini, field), getattr(yaml, field), 5.1e-7),
                  "ost.txt's %s = ost.yaml's to 1e-6" % field)

        ros = MonoCalibrator([board])
        ros.do_tarfile_calibration(archive)  # decodes and calibrates
        fx, cx = ros.intrinsics[0, 0], ros.intrinsics[0, 2]
        print("ROS on calib's archive: fx %.3f cx %.3f; calib: fx %.3f cx %.3f" %
              (fx, cx, ours.K[0], ours.K[2]))
        check(abs(fx - ours.K[0]) < 0.01 * ours.K[0] and abs(cx - ours.K[2]) < 5,
              "ROS's calibration of the archive is near calib's")

        # 2. calib reads ROS's archive (do_tarfile_save: ROS's own writer).
        ros.db = [(None, image_from_archive(tarfile.open(archive, "r"), n))
                  for n in names[:6]]
        ros_archive = os.path.join(tmp, "ros_calibrationdata.tar.gz")
        with tarfile.open(ros_archive, "w:gz") as tf:
            ros.do_tarfile_save(tf)
        back = run([calib_camera, "--tarfile=" + ros_archive,
                    "--board=chessboard:9x6:0.025", "--threads=1",
                    "--max_view_pictures=0", "--out_dir=" + os.path.join(tmp, "back")])
        check("ROS camera_calibration's calibration in the archive (ost.yaml)"
              in back.stdout, "calib_camera prints ROS's ost.yaml beside its result")
        check("warning" not in back.stderr or "ost." not in back.stderr,
              "calib_camera reads ROS's ost.yaml and ost.txt: " + back.stderr)
        print(back.stdout[back.stdout.rfind("ROS camera_calibration's"):])

    if failures:
        print("%d checks failed" % len(failures))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
