# rgbdflow_rigid: rigid transform between scaled SFM points and depth points by the
# Besl-McKay / Horn SVD closed form (eq. 6) with iterative threshold rejection (eq. 7)
# and a RANSAC start, the Table-2 report of a registration, and a seeded 3-point RANSAC
# for the rigid motion between paired 3D points with outliers.
find_package(nlohmann_json 3.11 REQUIRED)
rgbdflow_add_algo(NAME rigid SOURCES src/besl.cpp src/registration.cpp src/rigid_ransac.cpp
  DEPS rgbdflow::types Eigen3::Eigen PRIVATE_DEPS nlohmann_json::nlohmann_json)
