// `ffmpc view` as a user runs it: the files of the replay and study pages, data.js holding
// log.csv's values, plans.bin, meshes, the errors naming the bad file, and --serve answering
// HTTP on 127.0.0.1.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ffmpc_test/child_process.hpp"
#include "ffmpc_test/json.hpp"

namespace {

namespace fs = std::filesystem;
using ffmpc::test::Json;

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

// window.FFMPC_DATA of a page's data.js.
Json page_data(const fs::path& page) {
  const std::string text = slurp(page / "data.js");
  const std::string prefix = "window.FFMPC_DATA = ";
  EXPECT_TRUE(text.starts_with(prefix)) << text.substr(0, 80);
  EXPECT_TRUE(text.ends_with(";\n"));
  if (!text.starts_with(prefix) || text.size() < prefix.size() + 2) return nullptr;
  return ffmpc::test::parse_json(text.substr(prefix.size(), text.size() - prefix.size() - 2),
                                 (page / "data.js").string());
}

// log.csv by column, each number as read back by from_chars (the shortest form that reads back
// to the same double, as log.csv writes it).
std::map<std::string, std::vector<double>> read_log(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::size_t start = 0;
    for (const std::string& name : names) {
      const std::size_t end = std::min(line.find(',', start), line.size());
      double x = 0.0;
      std::from_chars(line.data() + start, line.data() + end, x);
      columns[name].push_back(x);
      start = end + 1;
    }
  }
  return columns;
}

// One HTTP/1.1 GET on 127.0.0.1:port: the status line and the body.
std::pair<std::string, std::string> http_get(std::uint16_t port, const std::string& target) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return {"connect failed", ""};
  }
  const std::string request =
      "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  ::send(fd, request.data(), request.size(), 0);
  std::string response;
  char buffer[65536];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) {
    response.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  const std::size_t end = response.find("\r\n\r\n");
  if (end == std::string::npos) return {response, ""};
  return {response.substr(0, response.find("\r\n")), response.substr(end + 4)};
}

// `ffmpc view ARGS --serve 0` started, and the port and path of the URL it prints.
struct Served {
  std::optional<ffmpc::test::ChildProcess> child;
  std::uint16_t port = 0;
  std::string path;
  std::string output;
};
Served serve(std::vector<std::string> argv, const fs::path& output) {
  argv.insert(argv.begin(), {FFMPC_BINARY, "view"});
  argv.insert(argv.end(), {"--serve", "0"});
  Served served{ffmpc::test::ChildProcess::spawn(argv, output.string()), 0, "", ""};
  const std::regex listening(R"(serving http://127\.0\.0\.1:([0-9]+)(/\S*) )");
  std::smatch match;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (served.child && std::chrono::steady_clock::now() < deadline) {
    served.output = ffmpc::test::read_file(output.string());
    if (std::regex_search(served.output, match, listening)) {
      served.port = static_cast<std::uint16_t>(std::stoi(match[1]));
      served.path = match[2];
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return served;
}

class View : public ::testing::Test {
 protected:
  // One short real run, shared by the tests (each works on its own copy).
  static void SetUpTestSuite() {
    base_ = fs::temp_directory_path() / ("ffmpc_view_test_" + std::to_string(::getpid()));
    fs::remove_all(base_);
    fs::create_directories(base_);
    const std::string command =
        std::string("env -u FFMPC_PLUGIN_PATH ") + FFMPC_BINARY + " run " + FFMPC_SOURCE_DIR +
        "/configs/polishing_force_feedback.toml --set plant.duration=1.2 "
        "--progress none --out " +
        (base_ / "run").string() + " >" + (base_ / "run.txt").string() + " 2>&1";
    run_exit_ = std::system(command.c_str());
  }
  static void TearDownTestSuite() { fs::remove_all(base_); }

  void SetUp() override {
    ASSERT_EQ(run_exit_, 0) << slurp(base_ / "run.txt");
    dir_ = base_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }

  // A copy of the shared run folder.
  fs::path run_copy(const std::string& name = "run") const {
    const fs::path copy = dir_ / name;
    fs::copy(base_ / "run", copy, fs::copy_options::recursive);
    return copy;
  }

  Outcome ffmpc(const std::string& args, const std::string& env = "") const {
    const fs::path out = dir_ / "stdout";
    const fs::path err = dir_ / "stderr";
    const std::string command = "env -u FFMPC_PLUGIN_PATH -u FFMPC_THREE_DIR " + env + " " +
                                FFMPC_BINARY + " " + args + " >" + out.string() + " 2>" +
                                err.string();
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  }

  static inline fs::path base_;
  static inline int run_exit_ = -1;
  fs::path dir_;
};

TEST_F(View, WritesTheReplayPageWithLogCsvsValues) {
  const fs::path run = run_copy();
  const Outcome o = ffmpc("view " + run.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("page: file://" + fs::absolute(run / "view/index.html").string()),
            std::string::npos)
      << o.out;
  for (const char* file :
       {"index.html", "data.js", "replay.js", "plot.js", "viewer.css", "three/three.min.js",
        "three/OrbitControls.js", "three/STLLoader.js", "three/ColladaLoader.js"}) {
    EXPECT_GT(fs::file_size(run / "view" / file), 0u) << file;
  }
  EXPECT_FALSE(fs::exists(run / "view/study.js"));
  const std::string html = slurp(run / "view/index.html");
  // Classic scripts from beside the page only: no module, nothing from the network.
  EXPECT_EQ(html.find("type=\"module\""), std::string::npos);
  EXPECT_EQ(html.find("http"), std::string::npos);
  EXPECT_NE(html.find("id=\"time-slider\""), std::string::npos);

  const Json data = page_data(run / "view");
  ASSERT_TRUE(data.is_object());
  EXPECT_EQ(data["kind"], "run");
  const auto log = read_log(run / "log.csv");
  const std::size_t rows = log.at("t").size();
  ASSERT_GT(rows, 2000u);
  for (const char* name : {"t", "p_x", "p_y", "p_z", "pref_x", "pref_y", "pref_z", "lambda_true_z",
                           "lambda_meas_z", "lambda_ref_z"}) {
    const Json& column = data["log"][name];
    ASSERT_EQ(column.size(), rows) << name;
    for (std::size_t r = 0; r < rows; ++r) {
      ASSERT_EQ(column[r].get<double>(), log.at(name)[r]) << name << " row " << r;
    }
  }
  const auto timing = read_log(run / "timing.csv");
  ASSERT_EQ(data["timing"]["solve_ms"].size(), timing.at("solve_ms").size());
  EXPECT_EQ(data["timing"]["solve_ms"].back().get<double>(), timing.at("solve_ms").back());
  EXPECT_TRUE(data["plans"].is_null());
  EXPECT_EQ(data["table"]["tilt_deg"], 0.0);
  EXPECT_EQ(data["summary"]["plant_cycles"].get<std::size_t>(), rows);

  // The robot: the iiwa's collision shapes, posed at every stride-th row (and the last); its
  // contact link sits on log.csv's p, which is the forward kinematics of its q.
  EXPECT_LT(data["robot"]["kinematics_gap_m"].get<double>(), 1e-9);
  const Json& links = data["robot"]["links"];
  std::size_t contact = links.size();
  for (std::size_t k = 0; k < links.size(); ++k) {
    EXPECT_EQ(links[k]["source"], "collision") << links[k]["name"];
    if (links[k]["name"] == data["robot"]["contact_frame"]) contact = k;
  }
  ASSERT_LT(contact, links.size());
  const std::size_t stride = data["frames"]["stride"];
  const Json& poses = data["frames"]["poses"];
  ASSERT_EQ(poses.size(), (rows - 1) / stride + 1 + ((rows - 1) % stride != 0 ? 1 : 0));
  EXPECT_LE(poses.size(), 2000u);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const std::size_t r = std::min(i * stride, rows - 1);
    ASSERT_EQ(data["frames"]["t"][i].get<double>(), log.at("t")[r]);
    const Json& pose = poses[i][contact];
    // Poses are written to 1e-7 m.
    EXPECT_NEAR(pose[0].get<double>(), log.at("p_x")[r], 1e-7) << "frame " << i;
    EXPECT_NEAR(pose[1].get<double>(), log.at("p_y")[r], 1e-7) << "frame " << i;
    EXPECT_NEAR(pose[2].get<double>(), log.at("p_z")[r], 1e-7) << "frame " << i;
  }

  // --out elsewhere; a second view of the same folder rewrites it.
  const Outcome again = ffmpc("view " + run.string() + " --out " + (dir_ / "elsewhere").string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(slurp(dir_ / "elsewhere/data.js"), slurp(run / "view/data.js"));
}

// plans.bin as the contract of docs/run_files.md writes it: `nodes` records of t, then per node
// time, p (3), lambda (3), q (nq).
std::string plans_file(int nodes, int nq, const std::vector<std::vector<double>>& records,
                       int version = 1) {
  Json names = Json::array({"t"});
  for (int k = 0; k < nodes; ++k) {
    for (const char* c : {"time", "p_x", "p_y", "p_z", "lambda_x", "lambda_y", "lambda_z"}) {
      names.push_back(std::string(c) + "_" + std::to_string(k));
    }
    for (int i = 0; i < nq; ++i)
      names.push_back("q_" + std::to_string(i) + "_" + std::to_string(k));
  }
  const Json header = {{"format", "ffmpc-plans"},
                       {"version", version},
                       {"nodes", nodes},
                       {"nq", nq},
                       {"record_doubles", names.size()},
                       {"record", names},
                       {"units", Json::object()},
                       {"formulation", "force_feedback"},
                       {"contact_frame", "contact"}};
  std::string out = header.dump() + "\n";
  for (const auto& record : records) {
    out.append(reinterpret_cast<const char*>(record.data()), record.size() * sizeof(double));
  }
  return out;
}

TEST_F(View, EmbedsThePlansAndDropsATrailingPartialRecord) {
  const fs::path run = run_copy();
  const int nodes = 3;
  const int nq = 6;
  const std::size_t record = 1 + nodes * (7 + nq);
  std::vector<std::vector<double>> records;
  for (int r = 0; r < 4; ++r) {
    std::vector<double> v(record);
    for (std::size_t i = 0; i < record; ++i) v[i] = r * 1000.0 + static_cast<double>(i) * 0.25;
    records.push_back(v);
  }
  std::string bytes = plans_file(nodes, nq, records);
  bytes.append(std::string(5 * sizeof(double), '\0'));  // a crashed run's partial record
  write_file(run / "plans.bin", bytes);
  const Outcome o = ffmpc("view " + run.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.err.find("partial record (40 bytes"), std::string::npos) << o.err;
  EXPECT_NE(o.out.find("4 plans"), std::string::npos) << o.out;
  const Json plans = page_data(run / "view")["plans"];
  ASSERT_EQ(plans["nodes"], nodes);
  ASSERT_EQ(plans["t"].size(), 4u);
  ASSERT_EQ(plans["p"].size(), 4u * nodes * 3);
  for (std::size_t r = 0; r < 4; ++r) {
    EXPECT_EQ(plans["t"][r].get<double>(), records[r][0]);
    for (std::size_t k = 0; k < nodes; ++k) {
      const std::size_t node = 1 + k * (7 + nq);
      EXPECT_EQ(plans["time"][r * nodes + k].get<double>(), records[r][node]);
      for (std::size_t a = 0; a < 3; ++a) {
        EXPECT_EQ(plans["p"][(r * nodes + k) * 3 + a].get<double>(), records[r][node + 1 + a]);
        EXPECT_EQ(plans["lambda"][(r * nodes + k) * 3 + a].get<double>(), records[r][node + 4 + a]);
      }
    }
  }
}

TEST_F(View, ReplaysThePlansARunRecorded) {
  const fs::path run = dir_ / "planned";
  Outcome o = ffmpc(std::string("run ") + FFMPC_SOURCE_DIR +
                    "/configs/polishing_force_feedback.toml --set plant.duration=0.4 --set "
                    "log.plans=true --progress none --out " +
                    run.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  o = ffmpc("view " + run.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  // plans.bin read here as its format says: the header line, then records of R doubles.
  const std::string bytes = slurp(run / "plans.bin");
  const std::size_t newline = bytes.find('\n');
  ASSERT_NE(newline, std::string::npos);
  const Json header = ffmpc::test::parse_json(bytes.substr(0, newline), "plans.bin");
  const std::size_t record = header["record_doubles"];
  const std::size_t nodes = header["nodes"];
  const std::size_t nq = header["nq"];
  ASSERT_EQ((bytes.size() - newline - 1) % (record * 8), 0u);
  const std::size_t records = (bytes.size() - newline - 1) / (record * 8);
  std::vector<double> values(records * record);
  std::memcpy(values.data(), bytes.data() + newline + 1, values.size() * sizeof(double));

  const Json plans = page_data(run / "view")["plans"];
  ASSERT_EQ(plans["records"], records);
  ASSERT_EQ(plans["every"], 1);
  ASSERT_EQ(plans["nodes"], nodes);
  ASSERT_EQ(plans["t"].size(), records);
  for (std::size_t r = 0; r < records; ++r) {
    const double* v = values.data() + r * record;
    ASSERT_EQ(plans["t"][r].get<double>(), v[0]);
    for (std::size_t k = 0; k < nodes; ++k) {
      const double* node = v + 1 + k * (7 + nq);
      ASSERT_EQ(plans["time"][r * nodes + k].get<double>(), node[0]);
      for (std::size_t a = 0; a < 3; ++a) {
        ASSERT_EQ(plans["p"][(r * nodes + k) * 3 + a].get<double>(), node[1 + a]);
        ASSERT_EQ(plans["lambda"][(r * nodes + k) * 3 + a].get<double>(), node[4 + a]);
      }
    }
  }
  // One plan per solve of timing.csv.
  EXPECT_EQ(records, read_log(run / "timing.csv").at("t").size());
}

TEST_F(View, KeepsAtMost2500PlansEvenlySpaced) {
  const fs::path run = run_copy();
  std::vector<std::vector<double>> records;
  for (int r = 0; r < 2501; ++r) {
    std::vector<double> v(1 + 1 * (7 + 6), 0.0);
    v[0] = 0.002 * r;
    records.push_back(v);
  }
  write_file(run / "plans.bin", plans_file(1, 6, records));
  const Outcome o = ffmpc("view " + run.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const Json plans = page_data(run / "view")["plans"];
  EXPECT_EQ(plans["records"], 2501);
  EXPECT_EQ(plans["every"], 2);
  ASSERT_EQ(plans["t"].size(), 1251u);
  for (std::size_t i = 0; i < 1251; ++i) {
    ASSERT_EQ(plans["t"][i].get<double>(), records[2 * i][0]) << i;
  }
}

TEST_F(View, RefusesBadInputNamingTheFile) {
  const auto expect_error = [&](const std::string& args, int code, const std::string& text,
                                const std::string& env = "") {
    const Outcome o = ffmpc(args, env);
    EXPECT_EQ(o.exit_code, code) << args << "\n" << o.err;
    EXPECT_NE(o.err.find(text), std::string::npos) << args << "\n" << o.err;
  };
  expect_error("view " + (dir_ / "nothing").string(), 2, "is not a folder");
  fs::create_directories(dir_ / "empty");
  expect_error("view " + (dir_ / "empty").string(), 2,
               "is neither a run folder (no log.csv) nor a study folder (no study.json)");

  const fs::path broken_plans = run_copy("broken_plans");
  write_file(broken_plans / "plans.bin", "not a header\n");
  expect_error("view " + broken_plans.string(), 2,
               (broken_plans / "plans.bin").string() +
                   ":1: error: the first line is not an "
                   "ffmpc-plans header");
  write_file(broken_plans / "plans.bin", plans_file(2, 6, {}, 2));
  expect_error("view " + broken_plans.string(), 2, "version 2 (this ffmpc reads version 1)");
  std::string wrong_size = plans_file(2, 6, {});
  wrong_size.replace(wrong_size.find("\"nq\":6"), 6, "\"nq\":5");
  write_file(broken_plans / "plans.bin", wrong_size);
  expect_error("view " + broken_plans.string(), 2, "record_doubles = 27 with nodes = 2 and nq = 5");

  const fs::path bad_log = run_copy("bad_log");
  std::string log = slurp(bad_log / "log.csv");
  log.replace(log.find('\n', log.find('\n') + 1) + 1, 1, "x");  // the third line's first field
  write_file(bad_log / "log.csv", log);
  expect_error("view " + bad_log.string(), 2, (bad_log / "log.csv").string() + ":3:");

  const fs::path no_column = run_copy("no_column");
  log = slurp(no_column / "log.csv");
  log.replace(log.find("lambda_ref_z"), 12, "lambda_rez_z");
  write_file(no_column / "log.csv", log);
  expect_error("view " + no_column.string(), 2, "no column 'lambda_ref_z'");

  const fs::path no_log = run_copy("no_log");
  fs::remove(no_log / "log.csv");
  expect_error("view " + no_log.string(), 2, "is neither a run folder (no log.csv)");

  const fs::path run = run_copy();
  expect_error("view " + run.string(), 1,
               "three.js is missing: no '" + (dir_ / "no_three/three.min.js").string() +
                   "' (`ffmpc view` copies Debian's libjs-three",
               "FFMPC_THREE_DIR=" + (dir_ / "no_three").string());
  EXPECT_FALSE(fs::exists(run / "view"));
  expect_error("view " + run.string() + " --urdf " + (dir_ / "none.urdf").string(), 2,
               "--urdf: no file");
  expect_error("view " + run.string() + " --serve 70000", 2, "70000 is not a port");
}

TEST_F(View, DrawsMeshesWhenTheirFilesAreThereElseTheCollisionShapes) {
  const fs::path run = run_copy();
  std::string urdf = slurp(fs::path(FFMPC_SOURCE_DIR) / "robots/iiwa14_ft_shell.urdf");
  const std::string l7 = "<link name=\"L7\">";
  ASSERT_NE(urdf.find(l7), std::string::npos);
  urdf.insert(urdf.find(l7) + l7.size(),
              "<visual><origin xyz=\"0 0 0.01\" rpy=\"0 0 0\"/><geometry><mesh "
              "filename=\"meshes/l7.stl\" scale=\"0.001 0.001 0.001\"/></geometry></visual>");
  write_file(dir_ / "robot.urdf", urdf);
  const std::string stl =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 10 0 0\nvertex 0 10 0\n"
      "endloop\nendfacet\nendsolid t\n";
  fs::create_directories(dir_ / "meshes");
  write_file(dir_ / "meshes/l7.stl", stl);

  const auto link = [](const Json& data, const std::string& name) {
    for (const Json& l : data["robot"]["links"]) {
      if (l["name"] == name) return l;
    }
    return Json();
  };
  Outcome o = ffmpc("view " + run.string() + " --urdf " + (dir_ / "robot.urdf").string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  Json data = page_data(run / "view");
  Json l7_drawn = link(data, "L7");
  EXPECT_EQ(l7_drawn["source"], "visual");
  ASSERT_EQ(data["robot"]["meshes"].size(), 1u);
  EXPECT_EQ(data["robot"]["meshes"][0]["format"], "stl");
  // "solid t\n..." in base64.
  EXPECT_TRUE(data["robot"]["meshes"][0]["base64"].get<std::string>().starts_with("c29saWQgdA"));
  EXPECT_EQ(l7_drawn["shapes"][0]["scale"], Json::array({0.001, 0.001, 0.001}));
  EXPECT_EQ(link(data, "L6")["source"], "collision");

  fs::remove(dir_ / "meshes/l7.stl");
  o = ffmpc("view " + run.string() + " --urdf " + (dir_ / "robot.urdf").string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  data = page_data(run / "view");
  EXPECT_EQ(link(data, "L7")["source"], "collision");
  EXPECT_TRUE(data["robot"]["meshes"].empty());
}

TEST_F(View, DashboardOfAStudyLinksTheRunsThatKeptTheirLog) {
  const std::string study =
      "[study]\npid = [true]\nseeds = [3]\ntilts_deg = [0.0, 4.0]\n"
      "set = [\"plant.duration=0.6\"]\nthreads = 2\n\n[[study.variant]]\n"
      "name = \"force_feedback\"\nconfig = \"" +
      std::string(FFMPC_SOURCE_DIR) + "/configs/polishing_force_feedback.toml\"\n";
  write_file(dir_ / "study.toml", study);
  for (const bool keep : {true, false}) {
    const fs::path out = dir_ / (keep ? "kept" : "not_kept");
    Outcome o = ffmpc("study " + (dir_ / "study.toml").string() + " --progress none --out " +
                      out.string() + (keep ? " --keep-logs" : ""));
    ASSERT_EQ(o.exit_code, 0) << o.err;
    o = ffmpc("view " + out.string());
    ASSERT_EQ(o.exit_code, 0) << o.err;
    EXPECT_NE(o.out.find(keep ? "dashboard of 2 runs, 2 with a replay"
                              : "dashboard of 2 runs, 0 with a replay"),
              std::string::npos)
        << o.out;
    EXPECT_TRUE(fs::exists(out / "view/study.js"));
    EXPECT_FALSE(fs::exists(out / "view/replay.js"));
    const Json data = page_data(out / "view");
    ASSERT_EQ(data["kind"], "study");
    const Json record = ffmpc::test::read_json(out / "study.json");
    ASSERT_EQ(data["runs"].size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      const Json& run = data["runs"][i];
      EXPECT_EQ(run["name"], record["runs"][i]["name"]);
      EXPECT_EQ(run["E_lambda_N"], record["runs"][i]["E_lambda_N"]);
      EXPECT_EQ(run["tilt_deg"], record["runs"][i]["tilt_deg"]);
      if (!keep) {
        EXPECT_TRUE(run["href"].is_null());
        continue;
      }
      const std::string href = run["href"];
      EXPECT_EQ(href, "../runs/" + run["name"].get<std::string>() + "/view/index.html");
      const fs::path replay = (out / "view" / href).parent_path();
      ASSERT_TRUE(fs::exists(replay / "index.html")) << replay;
      // The run's replay is built from the study's snapshot of its config (its tilt included).
      // Its three.js is the dashboard's, linked.
      EXPECT_TRUE(fs::equivalent(replay / "three/three.min.js", out / "view/three/three.min.js"));
      const Json replay_data = page_data(replay);
      EXPECT_EQ(replay_data["table"]["tilt_deg"], run["tilt_deg"]);
      EXPECT_EQ(replay_data["log"]["t"].size(),
                read_log(replay.parent_path() / "log.csv").at("t").size());
    }
    if (!keep) continue;
    // A run whose replay cannot be built is a point without a link; the dashboard stands.
    const std::string broken = data["runs"][1]["name"];
    write_file(out / "runs" / broken / "log.csv", "t,q_0\n0.1,x\n");
    o = ffmpc("view " + out.string());
    ASSERT_EQ(o.exit_code, 0) << o.err;
    EXPECT_NE(o.err.find("no replay of run '" + broken + "'"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find((out / "runs" / broken / "log.csv").string() + ":2:"), std::string::npos)
        << o.err;
    const Json partial = page_data(out / "view");
    EXPECT_TRUE(partial["runs"][0]["href"].is_string());
    EXPECT_TRUE(partial["runs"][1]["href"].is_null());
    // Served from the study folder, so that the dashboard's links resolve.
    Served served = serve({out.string()}, dir_ / "serve.txt");
    ASSERT_NE(served.port, 0) << served.output;
    EXPECT_EQ(served.path, "/view/");
    EXPECT_EQ(http_get(served.port, "/view/").second, slurp(out / "view/index.html"));
    const std::string replay = "/runs/" + data["runs"][0]["name"].get<std::string>() + "/view/";
    EXPECT_EQ(http_get(served.port, replay + "data.js").second,
              slurp(out / ("." + replay) / "data.js"));
    EXPECT_EQ(served.child->stop(SIGINT, std::chrono::seconds(5)), 0);
  }
}

TEST_F(View, ServesThePageOnLocalhostUntilCtrlC) {
  const fs::path run = run_copy();
  Served served = serve({run.string()}, dir_ / "serve.txt");
  ASSERT_NE(served.port, 0) << served.output;
  EXPECT_EQ(served.path, "/");
  for (const char* file : {"index.html", "data.js", "three/three.min.js"}) {
    const auto [status, body] = http_get(served.port, std::string("/") + file);
    EXPECT_EQ(status, "HTTP/1.1 200 OK") << file;
    EXPECT_EQ(body, slurp(run / "view" / file)) << file;
  }
  EXPECT_EQ(http_get(served.port, "/").second, slurp(run / "view/index.html"));
  EXPECT_EQ(http_get(served.port, "/missing.js").first, "HTTP/1.1 404 Not Found");
  EXPECT_EQ(http_get(served.port, "/../log.csv").first, "HTTP/1.1 404 Not Found");
  EXPECT_EQ(http_get(served.port, "/%2e%2e/log.csv").first, "HTTP/1.1 404 Not Found");
  EXPECT_EQ(served.child->stop(SIGINT, std::chrono::seconds(5)), 0);
}

}  // namespace
