target_sources(modalfold_core PRIVATE
  distance_algebra.cpp
  point_edge_distance.cpp
  point_triangle_distance.cpp
  edge_edge_distance.cpp
  edge_edge_mollifier.cpp
  barrier.cpp
  motion_bvh.cpp
  broad_phase.cpp
  relative_motion_tree.cpp
  height_field_certificate.cpp
  ccd.cpp
  periodic_patch.cpp
  periodic_image_contact.cpp
  triangle_intersection.cpp
  contact_constraints.cpp
  mirror_plane_contact.cpp
  contact_potential.cpp)
