# robot/: the machine, its reading types and its controllers.
semloc_library(semloc_robot semloc_worlds ZLIB::ZLIB Eigen3::Eigen)
