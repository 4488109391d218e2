// The in-tree mutation driver of a fuzz target (docs/architecture.md, "Fuzzing"). It runs every
// corpus file, then mutates corpus entries until the time budget is spent: bit flips, byte sets,
// inserts and deletes, chunk copies, splices of two entries, dictionary tokens (inserted, or
// swapped for another token found in the input), numbers replaced by boundary values, and
// integers and doubles written into binary inputs. The k-th mutated input depends on the seed and
// the corpus only, so a run is reproduced by its seed (and --runs). There is no coverage feedback:
// long, guided runs are afl++'s (scripts/fuzz-afl).
//
//   fuzz_<target> [--seed N] [--seconds S] [--runs N] [--dict FILE] [--artifacts DIR]
//                 [--max-size BYTES] [--timeout S] CORPUS_DIR_OR_FILE...
//
// A crash (a signal, a sanitizer report, a harness's own check, an input that runs longer than
// --timeout) saves the input to <artifacts>/crash-<target>-<seed>-<execution> and names it.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_target.hpp"

// Weak: defined by the sanitizer runtimes only.
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));
extern "C" int __lsan_do_recoverable_leak_check() __attribute__((weak));

namespace {

using Bytes = std::vector<std::uint8_t>;

struct Options {
  std::uint64_t seed = 1;
  double seconds = 0.0;  // total budget, corpus included; 0: the corpus only
  std::optional<std::uint64_t> runs;
  std::string dict;
  std::filesystem::path artifacts = ".";
  std::size_t max_size = 1 << 16;
  unsigned timeout = 10;  // s per input
  std::vector<std::filesystem::path> corpus;
};

// What the crash handlers need, prepared before each execution: they may only make system calls.
struct CrashState {
  const std::uint8_t* input = nullptr;
  std::size_t size = 0;
  std::array<char, 4096> path{};
  bool saved = false;
};
CrashState crash;

void write_all(int fd, const void* data, std::size_t size) {
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n <= 0) return;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

void write_text(const char* text) {
  write_all(STDERR_FILENO, text, std::strlen(text));
}

void save_crashing_input() {
  if (crash.saved || crash.input == nullptr) return;
  crash.saved = true;
  const int fd = ::open(crash.path.data(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    write_all(fd, crash.input, crash.size);
    ::close(fd);
  }
  write_text("fuzz: 1 crash; input saved to ");
  write_text(crash.path.data());
  write_text("\n");
}

void on_signal(int sig) {
  if (sig == SIGALRM) write_text("fuzz: the input ran longer than --timeout\n");
  save_crashing_input();
  ::signal(sig == SIGALRM ? SIGABRT : sig, SIG_DFL);
  ::raise(sig == SIGALRM ? SIGABRT : sig);
}

void install_crash_handlers() {
  // A stack overflow (deep recursion) is a SIGSEGV too: its handler needs a stack of its own.
  static std::array<char, 1 << 16> alternate_stack;
  stack_t stack{};
  stack.ss_sp = alternate_stack.data();
  stack.ss_size = alternate_stack.size();
  ::sigaltstack(&stack, nullptr);
  struct sigaction action {};
  action.sa_handler = on_signal;
  action.sa_flags = SA_ONSTACK;
  sigemptyset(&action.sa_mask);
  if (__sanitizer_set_death_callback != nullptr) {
    // The sanitizers report SIGSEGV, SIGBUS and SIGFPE themselves, then call this.
    __sanitizer_set_death_callback(save_crashing_input);
  } else {
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE}) ::sigaction(sig, &action, nullptr);
  }
  for (int sig : {SIGABRT, SIGILL, SIGALRM}) ::sigaction(sig, &action, nullptr);
}

Bytes read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// AFL's dictionary format: one `"token"` (optionally `name="token"`) a line, `\xNN`, `\\` and
// `\"` escapes, `#` comments.
std::vector<Bytes> read_dictionary(const std::string& path) {
  std::vector<Bytes> tokens;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    const std::size_t open = line.find('"');
    const std::size_t close = line.rfind('"');
    if (line.starts_with('#') || open == std::string::npos || close <= open) continue;
    Bytes token;
    for (std::size_t i = open + 1; i < close; ++i) {
      if (line[i] == '\\' && i + 1 < close && line[i + 1] == 'x' && i + 3 < close) {
        token.push_back(static_cast<std::uint8_t>(std::stoi(line.substr(i + 2, 2), nullptr, 16)));
        i += 3;
      } else if (line[i] == '\\' && i + 1 < close) {
        token.push_back(static_cast<std::uint8_t>(line[++i]));
      } else {
        token.push_back(static_cast<std::uint8_t>(line[i]));
      }
    }
    if (!token.empty()) tokens.push_back(std::move(token));
  }
  return tokens;
}

class Mutator {
 public:
  Mutator(std::uint64_t seed, const std::vector<Bytes>& corpus, const std::vector<Bytes>& tokens,
          std::size_t max_size)
      : rng_(seed), corpus_(corpus), tokens_(tokens), max_size_(max_size) {}

  // A corpus entry with 1 to 8 stacked mutations.
  Bytes next() {
    Bytes b = corpus_.empty() ? Bytes{} : corpus_[below(corpus_.size())];
    const std::size_t count = 1 + below(below(2) == 0 ? 2 : 8);
    for (std::size_t i = 0; i < count; ++i) mutate(b);
    if (b.size() > max_size_) b.resize(max_size_);
    return b;
  }

 private:
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng_() % n); }
  std::uint8_t byte() { return static_cast<std::uint8_t>(rng_()); }

  void mutate(Bytes& b) {
    switch (below(11)) {
      case 0: flip_bit(b); break;
      case 1: set_byte(b); break;
      case 2: insert_bytes(b); break;
      case 3: erase_bytes(b); break;
      case 4: copy_chunk(b); break;
      case 5: splice(b); break;
      case 6: insert_token(b); break;
      case 7: swap_token(b); break;
      case 8: replace_number(b); break;
      case 9: write_integer(b); break;
      default: write_double(b); break;
    }
  }

  void flip_bit(Bytes& b) {
    if (!b.empty()) b[below(b.size())] ^= static_cast<std::uint8_t>(1u << below(8));
  }
  void set_byte(Bytes& b) {
    static constexpr std::array<std::uint8_t, 8> kInteresting{0, 1, 0x7f, 0x80, 0xff, '"', '\n', 0};
    if (b.empty()) return;
    b[below(b.size())] = below(2) == 0 ? kInteresting[below(kInteresting.size())] : byte();
  }
  void insert_bytes(Bytes& b) {
    const std::size_t n = 1 + below(8);
    const std::uint8_t repeated = byte();
    Bytes chunk(n);
    const bool repeat = below(2) == 0;
    for (auto& c : chunk) c = repeat ? repeated : byte();
    b.insert(b.begin() + static_cast<std::ptrdiff_t>(below(b.size() + 1)), chunk.begin(),
             chunk.end());
  }
  void erase_bytes(Bytes& b) {
    if (b.empty()) return;
    const std::size_t at = below(b.size());
    const std::size_t limit =
        below(4) == 0 ? b.size() - at : std::min<std::size_t>(16, b.size() - at);
    const std::size_t n = 1 + below(limit);
    b.erase(b.begin() + static_cast<std::ptrdiff_t>(at),
            b.begin() + static_cast<std::ptrdiff_t>(at + n));
  }
  void copy_chunk(Bytes& b) {
    if (b.empty()) return;
    const std::size_t from = below(b.size());
    const std::size_t n = 1 + below(std::min<std::size_t>(64, b.size() - from));
    const Bytes chunk(b.begin() + static_cast<std::ptrdiff_t>(from),
                      b.begin() + static_cast<std::ptrdiff_t>(from + n));
    b.insert(b.begin() + static_cast<std::ptrdiff_t>(below(b.size() + 1)), chunk.begin(),
             chunk.end());
  }
  // A prefix of `b` and a suffix of another corpus entry.
  void splice(Bytes& b) {
    if (corpus_.empty()) return;
    const Bytes& other = corpus_[below(corpus_.size())];
    b.resize(below(b.size() + 1));
    b.insert(b.end(), other.begin() + static_cast<std::ptrdiff_t>(below(other.size() + 1)),
             other.end());
  }
  void insert_token(Bytes& b) {
    if (tokens_.empty()) return;
    const Bytes& t = tokens_[below(tokens_.size())];
    b.insert(b.begin() + static_cast<std::ptrdiff_t>(below(b.size() + 1)), t.begin(), t.end());
  }
  // A token of the dictionary found in `b` (from a random start), replaced by another one: a key
  // for another key, an element name for another.
  void swap_token(Bytes& b) {
    if (tokens_.empty() || b.empty()) return;
    const Bytes& from = tokens_[below(tokens_.size())];
    const Bytes& to = tokens_[below(tokens_.size())];
    const auto start = b.begin() + static_cast<std::ptrdiff_t>(below(b.size()));
    auto found = std::search(start, b.end(), from.begin(), from.end());
    if (found == b.end()) found = std::search(b.begin(), b.end(), from.begin(), from.end());
    if (found == b.end()) return;
    const auto at = found - b.begin();
    b.erase(found, found + std::ssize(from));
    b.insert(b.begin() + at, to.begin(), to.end());
  }
  // The digits of a number in a text input, replaced by a boundary value.
  void replace_number(Bytes& b) {
    static constexpr std::array<std::string_view, 18> kNumbers{"0",
                                                               "-1",
                                                               "1",
                                                               "-0.0",
                                                               "1e308",
                                                               "-1e308",
                                                               "1e-320",
                                                               "nan",
                                                               "inf",
                                                               "-inf",
                                                               "2147483648",
                                                               "-2147483649",
                                                               "9223372036854775807",
                                                               "18446744073709551616",
                                                               "0x7fffffff",
                                                               "1e999",
                                                               "4294967296",
                                                               "0.000001"};
    const auto digit = [](std::uint8_t c) { return c >= '0' && c <= '9'; };
    const auto start = b.begin() + static_cast<std::ptrdiff_t>(below(b.size() + 1));
    auto first = std::find_if(start, b.end(), digit);
    if (first == b.end()) first = std::find_if(b.begin(), start, digit);
    if (first == b.end() || !digit(*first)) return;
    const auto last = std::find_if(first, b.end(), [&](std::uint8_t c) {
      return !digit(c) && c != '.' && c != 'e' && c != 'E' && c != '-' && c != '+';
    });
    const std::string_view n = kNumbers[below(kNumbers.size())];
    const auto at = first - b.begin();
    b.erase(first, last);
    b.insert(b.begin() + at, n.begin(), n.end());
  }
  void write_integer(Bytes& b) {
    static constexpr std::array<std::uint64_t, 12> kValues{0,
                                                           1,
                                                           2,
                                                           3,
                                                           4,
                                                           0x7f,
                                                           0xff,
                                                           0x7fff'ffff,
                                                           0xffff'ffff,
                                                           0x8000'0000,
                                                           0x7fff'ffff'ffff'ffff,
                                                           0xffff'ffff'ffff'ffff};
    static constexpr std::array<std::size_t, 4> kWidths{1, 2, 4, 8};
    const std::size_t width = kWidths[below(kWidths.size())];
    if (b.size() < width) return;
    const std::uint64_t v = below(4) == 0 ? rng_() : kValues[below(kValues.size())];
    const std::size_t at = below(b.size() - width + 1);
    const bool big_endian = below(2) == 0;
    for (std::size_t i = 0; i < width; ++i) {
      b[at + (big_endian ? width - 1 - i : i)] = static_cast<std::uint8_t>(v >> (8 * i));
    }
  }
  void write_double(Bytes& b) {
    static constexpr std::array<double, 10> kValues{0.0,
                                                    -0.0,
                                                    1.0,
                                                    -1.0,
                                                    1e308,
                                                    -1e308,
                                                    4.9e-324,
                                                    std::numeric_limits<double>::infinity(),
                                                    -std::numeric_limits<double>::infinity(),
                                                    std::numeric_limits<double>::quiet_NaN()};
    if (b.size() < 8) return;
    const double v = kValues[below(kValues.size())];
    std::memcpy(&b[below(b.size() - 7) & ~std::size_t{7}], &v, 8);
  }

  std::mt19937_64 rng_;
  const std::vector<Bytes>& corpus_;
  const std::vector<Bytes>& tokens_;
  std::size_t max_size_;
};

std::optional<Options> parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--seed" && has_value) {
      o.seed = std::stoull(argv[++i]);
    } else if (arg == "--seconds" && has_value) {
      o.seconds = std::stod(argv[++i]);
    } else if (arg == "--runs" && has_value) {
      o.runs = std::stoull(argv[++i]);
    } else if (arg == "--dict" && has_value) {
      o.dict = argv[++i];
    } else if (arg == "--artifacts" && has_value) {
      o.artifacts = argv[++i];
    } else if (arg == "--max-size" && has_value) {
      o.max_size = std::stoull(argv[++i]);
    } else if (arg == "--timeout" && has_value) {
      o.timeout = static_cast<unsigned>(std::stoul(argv[++i]));
    } else if (arg.starts_with("--")) {
      return std::nullopt;
    } else {
      o.corpus.emplace_back(arg);
    }
  }
  return o;
}

// Every regular file of the folders (sorted by name) and the files named.
std::vector<std::filesystem::path> corpus_files(const std::vector<std::filesystem::path>& given) {
  std::vector<std::filesystem::path> files;
  for (const auto& p : given) {
    if (!std::filesystem::is_directory(p)) {
      files.push_back(p);
      continue;
    }
    std::vector<std::filesystem::path> inside;
    for (const auto& entry : std::filesystem::directory_iterator(p)) {
      if (entry.is_regular_file()) inside.push_back(entry.path());
    }
    std::sort(inside.begin(), inside.end());
    files.insert(files.end(), inside.begin(), inside.end());
  }
  return files;
}

class Runner {
 public:
  Runner(std::string target, const Options& o) : target_(std::move(target)), options_(o) {}

  void run(const Bytes& input) {
    ++executions_;
    const std::string path =
        (options_.artifacts / ("crash-" + target_ + "-" + std::to_string(options_.seed) + "-" +
                               std::to_string(executions_)))
            .string();
    crash.input = input.data();
    crash.size = input.size();
    std::snprintf(crash.path.data(), crash.path.size(), "%s", path.c_str());
    ::alarm(options_.timeout);
    LLVMFuzzerTestOneInput(input.data(), input.size());
    ::alarm(0);
    crash.input = nullptr;
  }
  [[nodiscard]] std::uint64_t executions() const { return executions_; }

 private:
  std::string target_;
  const Options& options_;
  std::uint64_t executions_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const std::string target = std::filesystem::path(argv[0]).filename().string();
  auto options = parse_options(argc, argv);
  if (!options || options->corpus.empty()) {
    std::fprintf(stderr,
                 "usage: %s [--seed N] [--seconds S] [--runs N] [--dict FILE] [--artifacts DIR] "
                 "[--max-size BYTES] [--timeout S] CORPUS_DIR_OR_FILE...\n",
                 target.c_str());
    return 2;
  }
  if (LLVMFuzzerInitialize != nullptr) LLVMFuzzerInitialize(&argc, &argv);
  install_crash_handlers();
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };

  std::vector<Bytes> corpus;
  Runner runner(target, *options);
  for (const auto& file : corpus_files(options->corpus)) {
    corpus.push_back(read_file(file));
    runner.run(corpus.back());
    // A leak is pinned on its corpus file here; in the mutation phase only the exit reports it.
    if (__lsan_do_recoverable_leak_check != nullptr && __lsan_do_recoverable_leak_check() != 0) {
      std::fprintf(stderr, "fuzz: leak on corpus file %s\n", file.c_str());
      return 1;
    }
  }
  const std::uint64_t corpus_runs = runner.executions();
  const std::vector<Bytes> tokens =
      options->dict.empty() ? std::vector<Bytes>{} : read_dictionary(options->dict);
  Mutator mutator(options->seed, corpus, tokens, options->max_size);
  const bool mutate = options->seconds > 0.0 || options->runs.has_value();
  while (mutate && (!options->runs || runner.executions() - corpus_runs < *options->runs) &&
         (options->seconds <= 0.0 || elapsed() < options->seconds)) {
    runner.run(mutator.next());
  }
  const double seconds = elapsed();
  std::printf(
      "%s: seed %llu: %llu executions (%llu corpus, %llu mutated) in %.1f s (%.0f/s), "
      "0 crashes\n",
      target.c_str(), static_cast<unsigned long long>(options->seed),
      static_cast<unsigned long long>(runner.executions()),
      static_cast<unsigned long long>(corpus_runs),
      static_cast<unsigned long long>(runner.executions() - corpus_runs), seconds,
      static_cast<double>(runner.executions()) / std::max(seconds, 1e-9));
  return 0;
}
