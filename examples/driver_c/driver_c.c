/* The reference robot driver: the smallest plant that ffmpc's controller can drive, written from
 * docs/protocol.md and interfaces/ffmpc.idl alone. The "robot" is a per-joint double integrator
 * q'' = tau / I, stepped in lockstep: publish a state, wait for the command answering it, apply
 * it, step, repeat. Replace step() and the measurement with a real robot's and keep the rest.
 *
 * It follows these sections of docs/protocol.md:
 *   "Topics and types"  the four topics, their fields, sizes and units;
 *   "QoS"               every writer and reader below, with the lease of the controller's side;
 *   "Handshake"         STARTING, peer_matched, waiting for the controller's peer_matched;
 *   "Lockstep"          one state per cycle, each answered by a command with its state_seq;
 *   "The torque"        tau = tau_ff + K0 (x - x0*), the safe torque for PLAN_SAFE_HOLD;
 *   "Notice"            the controller's rejections, printed;
 *   "Shutdown"          STOPPING before the writers are deleted.
 *
 * Usage: driver_c --domain D [--prefix ffmpc_] [--states N] [--rate-hz R] [--inertia I]
 *                 [--damping D] --q0 q1,q2,...
 * Cyclone's network comes from CYCLONEDDS_URI (configs/cyclonedds/loopback.xml on one host).
 * Exit 0 when every state was answered, 1 otherwise. */
#include <dds/dds.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ffmpc.h"

#define MAX_JOINTS 32
/* The controller's liveliness lease (transport.liveliness_ms): ours may not be longer. */
#define LEASE DDS_MSECS(500)
#define HEARTBEAT_PERIOD DDS_MSECS(200)

typedef struct {
  int domain;
  const char* prefix;
  long states;
  double rate_hz;
  double inertia;
  double damping;
  int n;  // joints: nq = nv = nu
  double q0[MAX_JOINTS];
} Options;

typedef struct {
  dds_entity_t participant, state_writer, command_reader, heartbeat_writer, heartbeat_reader,
      notice_reader, waitset, commands_waiting;
  ffmpc_Heartbeat heartbeat;
  dds_time_t heartbeat_sent;
  bool controller_matched;  // the controller's heartbeat says peer_matched
} Driver;

static void die(const char* what, dds_return_t rc) {
  fprintf(stderr, "driver_c: %s: %s\n", what, dds_strretcode(rc));
  exit(1);
}

static dds_entity_t checked(dds_entity_t e, const char* what) {
  if (e < 0) die(what, e);
  return e;
}

/* "QoS": the profile every endpoint starts from. */
static dds_qos_t* base_qos(void) {
  dds_qos_t* q = dds_create_qos();
  static const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, LEASE);
  dds_qset_data_representation(q, 1, xcdr1);
  return q;
}

static dds_entity_t topic(dds_entity_t p, const dds_topic_descriptor_t* d, const char* prefix,
                          const char* name) {
  char full[256];
  snprintf(full, sizeof full, "%s%s", prefix, name);
  return checked(dds_create_topic(p, d, full, NULL, NULL), full);
}

static void open_driver(Driver* dr, const Options* o) {
  memset(dr, 0, sizeof *dr);
  dr->participant = checked(dds_create_participant(o->domain, NULL, NULL), "participant");
  const dds_entity_t p = dr->participant;
  dds_qos_t* q = base_qos();
  /* State writer: reliable, keep-last 8 (never blocks), volatile, automatic lease. */
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 8);
  dr->state_writer = checked(
      dds_create_writer(p, topic(p, &ffmpc_RobotState_desc, o->prefix, "robot_state"), q, NULL),
      "state writer");
  /* Command reader: reliable, keep-all: every answer counts in lockstep. */
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  dr->command_reader = checked(
      dds_create_reader(p, topic(p, &ffmpc_JointCommand_desc, o->prefix, "joint_command"), q, NULL),
      "command reader");
  /* Notice reader: reliable, keep-last 8. */
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 8);
  dr->notice_reader =
      checked(dds_create_reader(p, topic(p, &ffmpc_Notice_desc, o->prefix, "notice"), q, NULL),
              "notice reader");
  /* Heartbeat writer and reader: keep-last 1 per role, transient-local. */
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  const dds_entity_t hb = topic(p, &ffmpc_Heartbeat_desc, o->prefix, "heartbeat");
  dr->heartbeat_writer = checked(dds_create_writer(p, hb, q, NULL), "heartbeat writer");
  dr->heartbeat_reader = checked(dds_create_reader(p, hb, q, NULL), "heartbeat reader");
  dds_delete_qos(q);
  dr->waitset = checked(dds_create_waitset(p), "waitset");
  dr->commands_waiting =
      checked(dds_create_readcondition(dr->command_reader, DDS_ANY_STATE), "read condition");
  dds_return_t rc = dds_waitset_attach(dr->waitset, dr->commands_waiting, 0);
  if (rc < 0) die("waitset attach", rc);
  dr->heartbeat.version = ffmpc_PROTOCOL_VERSION;
  dr->heartbeat.role = ffmpc_ROLE_PLANT;
  dr->heartbeat.status = ffmpc_STATUS_STARTING;
}

/* "Handshake": matched both ways, as this side sees it. */
static bool matched(const Driver* dr) {
  dds_publication_matched_status_t pub;
  dds_subscription_matched_status_t sub;
  if (dds_get_publication_matched_status(dr->state_writer, &pub) < 0) return false;
  if (dds_get_subscription_matched_status(dr->command_reader, &sub) < 0) return false;
  return pub.current_count > 0 && sub.current_count > 0;
}

/* Publishes the heartbeat when its status or peer_matched changed, or once per period. */
static void heartbeat(Driver* dr, ffmpc_NodeStatus status) {
  const bool m = matched(dr);
  const dds_time_t now = dds_time();
  if (dr->heartbeat_sent != 0 && status == dr->heartbeat.status &&
      m == dr->heartbeat.peer_matched && now - dr->heartbeat_sent < HEARTBEAT_PERIOD) {
    return;
  }
  if (dr->heartbeat_sent != 0) dr->heartbeat.seq++;
  dr->heartbeat.status = status;
  dr->heartbeat.peer_matched = m;
  dr->heartbeat.stamp_ns = now;
  const dds_return_t rc = dds_write(dr->heartbeat_writer, &dr->heartbeat);
  if (rc < 0) die("heartbeat write", rc);
  dr->heartbeat_sent = now;
}

/* The controller's heartbeats (our reader receives our own too: skipped by role), and its
 * notices. */
static void read_peer(Driver* dr) {
  void* samples[8] = {NULL};
  dds_sample_info_t infos[8];
  dds_return_t n = dds_take(dr->heartbeat_reader, samples, infos, 8, 8);
  for (dds_return_t i = 0; i < n; ++i) {
    const ffmpc_Heartbeat* h = samples[i];
    if (!infos[i].valid_data || h->role != ffmpc_ROLE_CONTROLLER) continue;
    if (h->version != ffmpc_PROTOCOL_VERSION) {
      fprintf(stderr, "driver_c: the controller speaks protocol version %u, this driver %u\n",
              h->version, ffmpc_PROTOCOL_VERSION);
      exit(1);
    }
    dr->controller_matched = h->peer_matched;
  }
  if (n > 0) dds_return_loan(dr->heartbeat_reader, samples, n);
  void* notices[8] = {NULL};
  n = dds_take(dr->notice_reader, notices, infos, 8, 8);
  for (dds_return_t i = 0; i < n; ++i) {
    const ffmpc_Notice* x = notices[i];
    if (!infos[i].valid_data || x->role != ffmpc_ROLE_CONTROLLER) continue;
    fprintf(stderr, "driver_c: controller notice (reason %d, field '%s'): %s\n", (int)x->reason,
            x->field, x->text);
  }
  if (n > 0) dds_return_loan(dr->notice_reader, notices, n);
}

/* "The torque": tau = tau_ff + K0 (x - x0*), x = (q, v), (q, v, tau) or (q, v, f_axes); the
 * safe torque -d v for a safe hold. Returns false for a command this driver must refuse. */
static bool command_torque(const ffmpc_JointCommand* c, const Options* o, const double* q,
                           const double* v, const double* tau_meas, double* tau) {
  const int n = o->n;
  if (c->version != ffmpc_PROTOCOL_VERSION || c->tau_ff._length != (uint32_t)n) return false;
  if (c->plan_status == ffmpc_PLAN_SAFE_HOLD) {
    for (int j = 0; j < n; ++j) tau[j] = -o->damping * v[j];
    return true;
  }
  double x[3 * MAX_JOINTS + 3];
  int nx = 0;
  if (c->feedback != ffmpc_FEEDBACK_NONE) {
    for (int j = 0; j < n; ++j) x[nx++] = q[j];
    for (int j = 0; j < n; ++j) x[nx++] = v[j];
    if (c->feedback == ffmpc_FEEDBACK_Q_V_TAU) {
      for (int j = 0; j < n; ++j) x[nx++] = tau_meas[j];
    } else if (c->feedback == ffmpc_FEEDBACK_Q_V_FORCE) {
      for (int axis = 0; axis < 3; ++axis) {
        if (c->force_axes & (1u << axis)) x[nx++] = 0.0; /* no force sensor: f = 0 */
      }
    }
  }
  if (c->x_ref._length != (uint32_t)nx || c->gain._length != (uint32_t)(n * nx)) return false;
  for (int i = 0; i < n; ++i) {
    double t = c->tau_ff._buffer[i];
    for (int k = 0; k < nx; ++k) t += c->gain._buffer[i * nx + k] * (x[k] - c->x_ref._buffer[k]);
    if (!isfinite(t)) return false;
    tau[i] = t;
  }
  return true;
}

/* Waits up to `timeout` for the command answering state `seq`; fills tau. */
static bool await_command(Driver* dr, const Options* o, uint64_t seq, dds_duration_t timeout,
                          const double* q, const double* v, const double* tau_meas, double* tau) {
  const dds_time_t deadline = dds_time() + timeout;
  for (;;) {
    void* samples[16] = {NULL};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(dr->command_reader, samples, infos, 16, 16);
    bool answered = false;
    for (dds_return_t i = 0; i < n; ++i) {
      const ffmpc_JointCommand* c = samples[i];
      if (!infos[i].valid_data || c->state_seq < seq) continue;
      if (command_torque(c, o, q, v, tau_meas, tau)) {
        answered = true;
      } else {
        fprintf(stderr, "driver_c: command seq %llu refused (version, size or value)\n",
                (unsigned long long)c->seq);
      }
    }
    if (n > 0) dds_return_loan(dr->command_reader, samples, n);
    if (answered) return true;
    const dds_time_t now = dds_time();
    if (now >= deadline) return false;
    read_peer(dr);
    heartbeat(dr, ffmpc_STATUS_RUNNING);
    const dds_duration_t left = deadline - now;
    (void)dds_waitset_wait(dr->waitset, NULL, 0, left < DDS_MSECS(50) ? left : DDS_MSECS(50));
  }
}

static void parse(int argc, char** argv, Options* o) {
  *o = (Options){.domain = -1,
                 .prefix = "ffmpc_",
                 .states = 1000,
                 .rate_hz = 2000.0,
                 .inertia = 1.0,
                 .damping = 2.0,
                 .n = 0};
  for (int i = 1; i + 1 < argc; i += 2) {
    const char* k = argv[i];
    const char* v = argv[i + 1];
    if (!strcmp(k, "--domain")) {
      o->domain = atoi(v);
    } else if (!strcmp(k, "--prefix")) {
      o->prefix = v;
    } else if (!strcmp(k, "--states")) {
      o->states = atol(v);
    } else if (!strcmp(k, "--rate-hz")) {
      o->rate_hz = atof(v);
    } else if (!strcmp(k, "--inertia")) {
      o->inertia = atof(v);
    } else if (!strcmp(k, "--damping")) {
      o->damping = atof(v);
    } else if (!strcmp(k, "--q0")) {
      for (char* s = (char*)v; *s && o->n < MAX_JOINTS; ++o->n) {
        o->q0[o->n] = strtod(s, &s);
        if (*s == ',') ++s;
      }
    } else {
      fprintf(stderr, "driver_c: unknown option %s\n", k);
      exit(2);
    }
  }
  if (o->domain < 0 || o->n == 0 || o->states <= 0 || !(o->rate_hz > 0) || !(o->inertia > 0)) {
    fprintf(stderr,
            "usage: driver_c --domain D --q0 q1,q2,... [--prefix P] [--states N] "
            "[--rate-hz R] [--inertia I] [--damping D]\n");
    exit(2);
  }
}

int main(int argc, char** argv) {
  Options o;
  parse(argc, argv, &o);
  Driver dr;
  open_driver(&dr, &o);

  /* "Handshake": STARTING until the first command; wait until both sides are matched. */
  const dds_time_t connect_deadline = dds_time() + DDS_SECS(30);
  while (!(matched(&dr) && dr.controller_matched)) {
    heartbeat(&dr, ffmpc_STATUS_STARTING);
    read_peer(&dr);
    if (dds_time() > connect_deadline) {
      fprintf(stderr, "driver_c: no controller on domain %d within 30 s\n", o.domain);
      return 1;
    }
    dds_sleepfor(DDS_MSECS(1));
  }

  const int n = o.n;
  const double dt = 1.0 / o.rate_hz;
  double q[MAX_JOINTS], v[MAX_JOINTS], tau[MAX_JOINTS], zero3[3] = {0.0, 0.0, 0.0};
  memcpy(q, o.q0, sizeof(double) * (size_t)n);
  memset(v, 0, sizeof v);
  memset(tau, 0, sizeof tau);
  ffmpc_RobotState s;
  memset(&s, 0, sizeof s);
  s.version = ffmpc_PROTOCOL_VERSION;
  s.awaits_command = true;
  s.rate_hz = o.rate_hz;
  s.run_cycles = (uint64_t)o.states;
  s.q = (dds_sequence_double){(uint32_t)n, (uint32_t)n, q, false};
  s.v = (dds_sequence_double){(uint32_t)n, (uint32_t)n, v, false};
  s.tau = (dds_sequence_double){(uint32_t)n, (uint32_t)n, tau, false};
  s.contact_force = (dds_sequence_double){3, 3, zero3, false}; /* 3 entries, even unsensed */

  long answered = 0;
  ffmpc_NodeStatus status = ffmpc_STATUS_STARTING;
  for (long k = 0; k < o.states; ++k) {
    /* "Lockstep": seq k is at time k / rate_hz; the first answer waits for the offline solve. */
    s.seq = (uint64_t)k;
    s.stamp_ns = (int64_t)llround((double)k * dt * 1e9);
    const dds_return_t rc = dds_write(dr.state_writer, &s);
    if (rc < 0) die("state write", rc);
    double next_tau[MAX_JOINTS];
    const dds_duration_t timeout = k == 0 ? DDS_SECS(30) : DDS_SECS(5);
    if (await_command(&dr, &o, (uint64_t)k, timeout, q, v, tau, next_tau)) {
      ++answered;
      status = ffmpc_STATUS_RUNNING;
    } else {
      /* No answer: the safe torque, and the heartbeat says so. */
      for (int j = 0; j < n; ++j) next_tau[j] = -o.damping * v[j];
      status = ffmpc_STATUS_SAFE_MODE;
    }
    heartbeat(&dr, status);
    /* The robot: q'' = tau / I per joint, semi-implicit Euler. */
    for (int j = 0; j < n; ++j) {
      tau[j] = next_tau[j];
      v[j] += dt * tau[j] / o.inertia;
      q[j] += dt * v[j];
    }
  }
  /* "Shutdown": STOPPING first, then the writers go with the participant. */
  heartbeat(&dr, ffmpc_STATUS_STOPPING);
  dds_sleepfor(DDS_MSECS(100));
  dds_delete(dr.participant);
  printf("driver_c: published %ld answered %ld\n", o.states, answered);
  return answered == o.states ? 0 : 1;
}
