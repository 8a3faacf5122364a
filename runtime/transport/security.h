// DDS Security (OMG DDS Security 1.1 builtin plugins: PKI-DH authentication,
// Access-Permissions, AES-GCM-GMAC) for both backends, and the partition convention that
// binds a vehicle's DDS identity to the sender id inside its messages.
//
// Trust model: every participant proves an identity certificate signed by the fleet CA; the
// signed permissions document of vehicle_<i> lets it publish only in partition "sdv_<i>",
// which both vendors enforce locally (create_datawriter fails) and remotely (a reader's
// access control rejects a writer whose partition the remote permissions do not allow).
// A receiver that sees partition sdv_<i> on a sample therefore knows an authenticated
// vehicle_<i> wrote it, and rejects the message if its header names another sender.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/status.h"

namespace v2v::runtime {

// File paths (plain paths, not "file:" URIs). Empty identity_certificate: plain DDS.
struct SecurityFiles {
  std::string identity_ca;
  std::string identity_certificate;
  std::string private_key;
  std::string permissions_ca;
  std::string governance;   // signed (S/MIME) governance document
  std::string permissions;  // signed (S/MIME) permissions document
  bool enabled() const { return !identity_certificate.empty(); }
};

// The material of `identity` ("vehicle_3", "fleet_manager", "observer", "rogue/vehicle_0")
// in a directory made by deploy/security/make_fleet_pki.sh. The CA and governance come from
// the identity's own CA directory (so rogue/vehicle_0 brings the rogue CA). kNotFound, naming
// the missing file and the script, if anything is absent.
StatusOr<SecurityFiles> FleetPkiIdentity(const std::string& pki_dir, const std::string& identity);

// Partitions used in secure mode (plain mode keeps the default partition so any DDS program
// can subscribe without configuration).
std::string VehiclePartition(uint32_t sender_id);         // "sdv_<id>"
inline constexpr const char* kAnyVehiclePartition = "sdv_*";  // readers
inline constexpr const char* kFleetControlPartition = "fleet_control";
// The sender id a partition name stands for; nullopt for anything but "sdv_<digits>".
std::optional<uint32_t> VehicleOfPartition(const std::string& partition);
// Whether a sample from a writer in `writer_partition` may claim `sender_id`: a vehicle
// partition must name that sender; without one, only plain DDS (secure == false) trusts the
// header. The one rule the node and the scorer apply (identity_mismatch otherwise).
inline bool WriterMayClaim(const std::string& writer_partition, uint32_t sender_id, bool secure) {
  const std::optional<uint32_t> writer = VehicleOfPartition(writer_partition);
  return writer ? *writer == sender_id : !secure;
}

}  // namespace v2v::runtime
