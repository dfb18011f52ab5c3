# tests for core/solvers
calib_add_test(NAME umeyama SRCS umeyama_test.cc
               LINK_LIBS calib::core_solvers calib::core_synthetic)
calib_add_test(NAME homography SRCS homography_test.cc
               LINK_LIBS calib::core_solvers ${OpenCV_LIBS})
calib_add_test(NAME zhang SRCS zhang_test.cc
               LINK_LIBS calib::core_solvers ${OpenCV_LIBS})
calib_add_test(NAME hand_eye SRCS hand_eye_test.cc
               LINK_LIBS calib::core_solvers ${OpenCV_LIBS})
calib_add_test(NAME pnp SRCS pnp_test.cc
               LINK_LIBS calib::core_solvers calib::core_camera)
calib_add_test(NAME pnp_corner_orders SRCS pnp_corner_orders_test.cc
               LINK_LIBS calib::core_solvers calib::core_camera)
