target_sources(modalfold_core PRIVATE
  column_groups.cpp
  geodesic_acceleration.cpp
  huge_page_memory.cpp
  line_search.cpp
  merged_hessian.cpp
  newton_loop.cpp
  shifted_factorization.cpp
  solve_memory.cpp
  sparse_cholesky.cpp
  static_solver.cpp
  rotation_following_path.cpp
  trust_region.cpp
  upper_hessian_entries.cpp)
