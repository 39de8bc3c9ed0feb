// The Mapper's registration information (MapperConfig::info_*): what a registration tells about
// the pose, for the pose graphs (the online back end, the batch pass) and the published
// covariance's model. The model itself is backend/registration_information.hpp.

#include "sparse_nav/core/slam/backend/registration_information.hpp"
#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::core {

Eigen::Matrix3d Mapper::registrationInformation(const IcpResult<2>& icp) const {
  RegistrationInformationConfig c;
  c.effective_points = config_.info_effective_points;
  c.sigma_min = config_.info_sigma_min;
  c.floor_xy = config_.info_floor_xy;
  c.floor_yaw = config_.info_floor_yaw;
  return core::registrationInformation(icp, c);
}

}  // namespace sparse_nav::core
