#pragma once
// DDS Security for the nodes (transport.security, docs/dds.md "DDS Security"): Cyclone's
// authentication, access-control and cryptographic plugins, configured per participant through
// the dds.sec.* properties of the participant's QoS (the OMG DDS Security names). A participant
// with these properties joins only peers that authenticate with a certificate of the same CA and
// whose signed permissions allow what they do; the governance (docs/protocol.md, "Security")
// says what is encrypted. Unset: no security, as before.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/transport/dds.hpp"
#include "ffmpc/transport/log.hpp"

namespace ffmpc::transport {

// The files of one participant, absolute. The CA certificates are public, the private key is the
// participant's own; governance and permissions are S/MIME documents signed by the permissions CA.
struct SecurityFiles {
  std::filesystem::path governance;
  std::filesystem::path permissions;
  std::filesystem::path permissions_ca;
  std::filesystem::path identity_ca;
  std::filesystem::path identity_certificate;
  std::filesystem::path private_key;
  static void declare(Declaration<SecurityFiles>& d);
};

// Reads [transport.security]: the six keys above, all required, each a file relative to the
// config's directory, whose contents look like what the key names (a PEM certificate, a PEM
// private key, an S/MIME signed document), the key that of the certificate and the certificate
// signed by the identity CA; an error names the key and its position otherwise.
[[nodiscard]] Result<SecurityFiles> read_security_files(const ConfigView& table);

// The files of `identity` ("plant", "controller", "rogue") in a folder made by
// scripts/dds_security_keys: <identity>.pem/.key, ca.pem as both CAs, governance.p7s,
// permissions_<identity>.p7s. Not checked (read_security_files checks a config's files).
[[nodiscard]] SecurityFiles security_files_in(const std::filesystem::path& dir,
                                              const std::string& identity);

// The folder the three plugins are loaded from: where this build found
// libdds_security_auth.so (Debian: /usr/lib/<arch>/libddsc0debian); empty when it found none.
[[nodiscard]] const std::string& security_plugin_dir();

// The participant QoS carrying the plugins' paths and `files` as dds.sec.* properties; an error
// when this build found no plugins.
[[nodiscard]] Result<Qos> security_qos(const SecurityFiles& files);

// "DDS Security on (identity <cert>, governance <file>)": for start-up and `ffmpc check` lines.
[[nodiscard]] std::string describe(const SecurityFiles& files);

// Cyclone reports why security refused something only in its own log, from its own threads: the
// local files at participant creation ("Subject name is invalid"), a peer whose handshake failed,
// a remote participant "not allowed". While a tap lives, Cyclone's errors and warnings go to
// `sink` ("Cyclone DDS: ...", a repeated line once) instead of stderr, so that they reach the
// node's log (transport.log). Of every domain of the process: Cyclone's security plugins do not
// say which domain a message is about.
class CycloneLogTap {
 public:
  [[nodiscard]] static std::unique_ptr<CycloneLogTap> open(LogSink sink);
  CycloneLogTap(const CycloneLogTap&) = delete;
  CycloneLogTap& operator=(const CycloneLogTap&) = delete;
  ~CycloneLogTap();
  // The newest error line Cyclone wrote while the tap lived (without Cyclone's
  // time and thread header), or empty.
  [[nodiscard]] std::string last_error() const;

 private:
  explicit CycloneLogTap(LogSink sink) : sink_(std::move(sink)) {}
  friend struct CycloneLogForwarder;
  LogSink sink_;
  mutable std::mutex mutex_;
  std::string last_error_;
  std::string last_line_;
};

}  // namespace ffmpc::transport
