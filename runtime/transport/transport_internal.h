// Backend constructors, used only by the factory in transport.cc.
#pragma once

#include <memory>
#include <string>

#include "runtime/transport/raw_path.h"
#include "runtime/transport/transport.h"

namespace v2v::runtime::internal {

StatusOr<std::unique_ptr<Transport>> CreateCycloneTransport(const TransportOptions& options);
StatusOr<std::unique_ptr<Transport>> CreateFastDdsTransport(const TransportOptions& options);
StatusOr<std::unique_ptr<Transport>> CreateInProcessTransport(const TransportOptions& options);

StatusOr<std::unique_ptr<RawFeaturePath>> CreateCycloneRaw(bool writer, const std::string& topic, const QosProfile& q);
StatusOr<std::unique_ptr<RawFeaturePath>> CreateFastDdsRaw(bool writer, const std::string& topic, const QosProfile& q);

// Loads Fast DDS XML profiles once per distinct text (process-wide).
Status EnsureFastDdsProfiles(const std::string& xml, const std::string& source);

// The vendor XML to use: the named file, or the built-in copy of deploy/dds/<file>.
StatusOr<std::string> VendorConfigXml(const TransportOptions& options, const char* builtin);

}  // namespace v2v::runtime::internal
