ffmpc_add_module(experiment
  SOURCES src/metrics.cpp src/stream_file.cpp src/plans_file.cpp src/run_log.cpp src/closed_loop.cpp
          src/study.cpp
  DEPS ffmpc::core ffmpc::plugin ffmpc::multibody ffmpc::ocp ffmpc::solver ffmpc::mpc
       ffmpc::plant Eigen3::Eigen)
