target_sources(modalfold_core PRIVATE
  in_plane_rigid_modes.cpp
  linear_modes.cpp
  strain_space_mode.cpp)
