target_sources(modalfold_core PRIVATE
  coarse_start.cpp
  compliant_solver.cpp
  extrapolation.cpp
  extrapolation_schedule.cpp
  fold_angle_search.cpp
  step_metrics.cpp
  strain_space_continuation.cpp
  sub_step_retry.cpp)
