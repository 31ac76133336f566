target_sources(modalfold_core PRIVATE
  compliant_solver.cpp
  extrapolation.cpp
  fold_angle_search.cpp
  step_metrics.cpp)
