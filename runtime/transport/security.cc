#include "runtime/transport/security.h"

#include <sys/stat.h>

namespace v2v::runtime {
namespace {

bool Exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

StatusOr<SecurityFiles> FleetPkiIdentity(const std::string& pki_dir, const std::string& identity) {
  if (pki_dir.empty()) return InvalidArgumentError("no PKI directory given");
  if (identity.empty() || identity.find("..") != std::string::npos)
    return InvalidArgumentError("bad identity name '" + identity + "'");
  // "rogue/vehicle_0": the CA directory is the part before the last '/'.
  const size_t slash = identity.rfind('/');
  const std::string ca_dir = slash == std::string::npos ? pki_dir : pki_dir + "/" + identity.substr(0, slash);
  const std::string id_dir = pki_dir + "/" + identity;
  SecurityFiles f;
  f.identity_ca = f.permissions_ca = ca_dir + "/ca.pem";
  f.governance = ca_dir + "/governance.p7s";
  f.identity_certificate = id_dir + "/cert.pem";
  f.private_key = id_dir + "/key.pem";
  f.permissions = id_dir + "/permissions.p7s";
  for (const std::string* p : {&f.identity_ca, &f.governance, &f.identity_certificate, &f.private_key, &f.permissions})
    if (!Exists(*p))
      return Status(StatusCode::kNotFound, "DDS Security: missing " + *p +
                                               " (make the fleet PKI with deploy/security/make_fleet_pki.sh DIR N)");
  return f;
}

std::string VehiclePartition(uint32_t sender_id) { return "sdv_" + std::to_string(sender_id); }

std::optional<uint32_t> VehicleOfPartition(const std::string& partition) {
  if (partition.size() <= 4 || partition.size() > 14 || partition.compare(0, 4, "sdv_") != 0) return std::nullopt;
  uint64_t v = 0;
  for (size_t i = 4; i < partition.size(); ++i) {
    if (partition[i] < '0' || partition[i] > '9') return std::nullopt;
    v = v * 10 + static_cast<uint64_t>(partition[i] - '0');
  }
  if (v > UINT32_MAX) return std::nullopt;
  return static_cast<uint32_t>(v);
}

}  // namespace v2v::runtime
