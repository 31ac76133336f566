modalfold_add_test(contact_test SOURCES
  distance_test.cpp
  barrier_test.cpp
  ccd_test.cpp
  broad_phase_test.cpp
  contact_potential_test.cpp
  extrapolation_contact_test.cpp
  mirror_plane_contact_test.cpp
  far_certificate_test.cpp
  height_field_certificate_test.cpp
  relative_motion_tree_test.cpp
  pair_filter_test.cpp
  periodic_image_contact_test.cpp
  step_memory_test.cpp
  projected_barrier_hessian_test.cpp)
