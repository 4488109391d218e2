#include "ffmpc/transport/security.hpp"

#include <fmt/format.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string_view>
#include <vector>

namespace ffmpc::transport {

namespace {

// What the start of each kind of file must contain: a wrong file (a certificate given as the key,
// an unsigned XML as the governance) fails at load naming the key, not at the handshake.
struct Expected {
  std::string_view key;
  std::filesystem::path SecurityFiles::*field;
  std::string_view marker;
  std::string_view what;
};

constexpr std::array<Expected, 6> kFiles{{
    {"governance", &SecurityFiles::governance, "application/x-pkcs7-signature",
     "an S/MIME document signed by the permissions CA (openssl smime -sign -text)"},
    {"permissions", &SecurityFiles::permissions, "application/x-pkcs7-signature",
     "an S/MIME document signed by the permissions CA (openssl smime -sign -text)"},
    {"permissions_ca", &SecurityFiles::permissions_ca, "-----BEGIN CERTIFICATE-----",
     "a PEM certificate"},
    {"identity_ca", &SecurityFiles::identity_ca, "-----BEGIN CERTIFICATE-----",
     "a PEM certificate"},
    {"identity_certificate", &SecurityFiles::identity_certificate, "-----BEGIN CERTIFICATE-----",
     "a PEM certificate"},
    {"private_key", &SecurityFiles::private_key, "PRIVATE KEY-----", "a PEM private key"},
}};

// The first few kB: every marker sits in a file's header.
std::string head_of(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text(4096, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text;
}

struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};

std::unique_ptr<X509, X509Free> read_certificate(const std::filesystem::path& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "r"), &std::fclose);
  if (!f) return nullptr;
  return std::unique_ptr<X509, X509Free>(PEM_read_X509(f.get(), nullptr, nullptr, nullptr));
}

std::unique_ptr<EVP_PKEY, KeyFree> read_private_key(const std::filesystem::path& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "r"), &std::fclose);
  if (!f) return nullptr;
  return std::unique_ptr<EVP_PKEY, KeyFree>(
      PEM_read_PrivateKey(f.get(), nullptr, nullptr, nullptr));
}

// What Cyclone checks only at the handshake, or not at all on this side: that the key belongs to
// the certificate (a wrong one fails every handshake, reported by the peer only) and that the
// identity CA signed the certificate.
Status check_identity(const ConfigView& t, const SecurityFiles& files) {
  const auto cert = read_certificate(files.identity_certificate);
  if (!cert) {
    return std::unexpected(t.error("identity_certificate", "cannot be read as a PEM certificate"));
  }
  const auto key = read_private_key(files.private_key);
  if (!key) {
    return std::unexpected(
        t.error("private_key",
                "cannot be read as a PEM private key without a password (Cyclone's "
                "plugin takes none from ffmpc)"));
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    return std::unexpected(
        t.error("private_key",
                fmt::format("'{}' is not the key of the identity certificate '{}'",
                            files.private_key.string(), files.identity_certificate.string())));
  }
  const auto ca = read_certificate(files.identity_ca);
  if (!ca) return std::unexpected(t.error("identity_ca", "cannot be read as a PEM certificate"));
  if (X509_verify(cert.get(), X509_get0_pubkey(ca.get())) != 1) {
    return std::unexpected(
        t.error("identity_certificate",
                fmt::format("'{}' is not signed by the identity CA '{}'",
                            files.identity_certificate.string(), files.identity_ca.string())));
  }
  return {};
}

}  // namespace

void SecurityFiles::declare(Declaration<SecurityFiles>& d) {
  for (const Expected& e : kFiles) {
    d.key(std::string(e.key), e.field).required().doc(fmt::format("{}, beside the config", e.what));
  }
}

Result<SecurityFiles> read_security_files(const ConfigView& t) {
  SecurityFiles files = FFMPC_TRY(parse<SecurityFiles>(t));
  for (const Expected& e : kFiles) {
    std::filesystem::path& path = files.*e.field;
    if (head_of(path).find(e.marker) == std::string::npos) {
      return std::unexpected(t.error(e.key, fmt::format("'{}' is not {}", path.string(), e.what)));
    }
    path = std::filesystem::absolute(path).lexically_normal();
  }
  if (auto ok = check_identity(t, files); !ok) return std::unexpected(ok.error());
  return files;
}

SecurityFiles security_files_in(const std::filesystem::path& dir, const std::string& identity) {
  const std::filesystem::path d = std::filesystem::absolute(dir).lexically_normal();
  return SecurityFiles{.governance = d / "governance.p7s",
                       .permissions = d / ("permissions_" + identity + ".p7s"),
                       .permissions_ca = d / "ca.pem",
                       .identity_ca = d / "ca.pem",
                       .identity_certificate = d / (identity + ".pem"),
                       .private_key = d / (identity + ".key")};
}

const std::string& security_plugin_dir() {
  static const std::string dir = FFMPC_DDS_SECURITY_DIR;
  return dir;
}

Result<Qos> security_qos(const SecurityFiles& files) {
  if (security_plugin_dir().empty()) {
    return fail(ErrorKind::transport,
                "transport.security is set, but this build of ffmpc found no Cyclone DDS Security "
                "plugins (libdds_security_auth.so; Debian: package libddsc0debian) when it was "
                "configured");
  }
  Qos qos;
  auto set = [&](const char* name, const std::string& value) {
    dds_qset_prop(qos.get(), name, value.c_str());
  };
  auto plugin = [&](std::string_view name) {
    return fmt::format("{}/libdds_security_{}.so", security_plugin_dir(), name);
  };
  // Cyclone takes the files as URIs ("file:" + path) and the plugins as paths with their init and
  // finalize entry points (the names its own plugins export).
  set("dds.sec.auth.library.path", plugin("auth"));
  set("dds.sec.auth.library.init", "init_authentication");
  set("dds.sec.auth.library.finalize", "finalize_authentication");
  set("dds.sec.access.library.path", plugin("ac"));
  set("dds.sec.access.library.init", "init_access_control");
  set("dds.sec.access.library.finalize", "finalize_access_control");
  set("dds.sec.crypto.library.path", plugin("crypto"));
  set("dds.sec.crypto.library.init", "init_crypto");
  set("dds.sec.crypto.library.finalize", "finalize_crypto");
  set("dds.sec.auth.identity_ca", "file:" + files.identity_ca.string());
  set("dds.sec.auth.identity_certificate", "file:" + files.identity_certificate.string());
  set("dds.sec.auth.private_key", "file:" + files.private_key.string());
  set("dds.sec.access.permissions_ca", "file:" + files.permissions_ca.string());
  set("dds.sec.access.governance", "file:" + files.governance.string());
  set("dds.sec.access.permissions", "file:" + files.permissions.string());
  return qos;
}

std::string describe(const SecurityFiles& files) {
  return fmt::format("DDS Security on (identity {}, governance {})",
                     files.identity_certificate.string(), files.governance.string());
}

// Installed once, never removed (dds_set_log_sink waits for the threads in the sink, so changing
// it under our mutex could deadlock). Without a tap it writes to stderr as Cyclone's default sink
// does; with one, the taps' sinks say it (the nodes' default sink writes to stderr too).
struct CycloneLogForwarder {
  std::mutex mutex;
  std::vector<CycloneLogTap*> taps;

  static CycloneLogForwarder& instance() {
    static CycloneLogForwarder forwarder;
    static std::once_flag installed;
    std::call_once(installed, [] { dds_set_log_sink(&CycloneLogForwarder::write, nullptr); });
    return forwarder;
  }

  static void write(void* /*unused*/, const dds_log_data_t* data) {
    auto& self = instance();
    const std::lock_guard lock(self.mutex);
    const bool error = (data->priority & (DDS_LC_ERROR | DDS_LC_FATAL)) != 0;
    const bool warning = (data->priority & DDS_LC_WARNING) != 0;
    if (self.taps.empty() || (!error && !warning)) {
      // Cyclone's header (time, domain, thread) sits just before the message, which has no
      // newline.
      std::fwrite(data->message - data->hdrsize, 1, data->hdrsize + data->size, stderr);
      std::fputc('\n', stderr);
      std::fflush(stderr);
      return;
    }
    std::string_view text(data->message, data->size);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.remove_suffix(1);
    for (CycloneLogTap* tap : self.taps) {
      const std::lock_guard tap_lock(tap->mutex_);
      if (error) tap->last_error_ = std::string(text);
      // A failed handshake is reported once per handshake message: one line says it.
      if (text == tap->last_line_) continue;
      tap->last_line_ = std::string(text);
      if (tap->sink_) {
        tap->sink_(error ? LogLevel::error : LogLevel::warning,
                   fmt::format("Cyclone DDS: {}", text));
      }
    }
  }
};

std::unique_ptr<CycloneLogTap> CycloneLogTap::open(LogSink sink) {
  std::unique_ptr<CycloneLogTap> tap(new CycloneLogTap(std::move(sink)));
  auto& forwarder = CycloneLogForwarder::instance();
  const std::lock_guard lock(forwarder.mutex);
  forwarder.taps.push_back(tap.get());
  return tap;
}

CycloneLogTap::~CycloneLogTap() {
  auto& forwarder = CycloneLogForwarder::instance();
  const std::lock_guard lock(forwarder.mutex);
  std::erase(forwarder.taps, this);
}

std::string CycloneLogTap::last_error() const {
  const std::lock_guard lock(mutex_);
  return last_error_;
}

}  // namespace ffmpc::transport
