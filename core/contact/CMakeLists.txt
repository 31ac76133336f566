# Contact by concept (docs/contact.md): the entry point here, its parts in subfolders.
target_sources(modalfold_core PRIVATE
  contact_potential.cpp
  distance/distance_algebra.cpp
  distance/point_edge_distance.cpp
  distance/point_triangle_distance.cpp
  distance/edge_edge_distance.cpp
  distance/edge_edge_mollifier.cpp
  distance/triangle_intersection.cpp
  broad_phase/motion_bvh.cpp
  broad_phase/broad_phase.cpp
  certificates/relative_motion_tree.cpp
  certificates/height_field_certificate.cpp
  ccd/ccd.cpp
  potentials/barrier.cpp
  potentials/contact_constraints.cpp
  potentials/projected_barrier_hessian.cpp
  potentials/step_memory.cpp
  potentials/self_contact_potential.cpp
  potentials/mirror_plane_contact.cpp
  potentials/periodic_patch.cpp
  potentials/periodic_image_contact.cpp)
