/* A plain Cyclone DDS program that knows only idl/ros2/ (no v2v library, no ROS 2): plays
 * sweep recordings (vehicle/sweep_recording.h: sweeps.txt + PCD files) onto DDS the way a LiDAR
 * driver and a localiser would — per sweep, at its end on the wall clock, a nav_msgs/Odometry
 * with the vehicle's pose at the sweep's start and a sensor_msgs/PointCloud2 (x y z intensity,
 * float32, frame base_link) stamped with the sweep's start; best effort, keep last 5 (ROS 2's
 * sensor-data QoS). Stamps are the recording's starts + one offset, a whole second 1-2 s after
 * every writer has a reader; printed as `offset_ns OFFSET`. Several players (one per vendor) of
 * one run share the offset: with SYNC_DIR=DIR SYNC_PLAYERS=N each announces its readiness in
 * DIR and all take the offset from the latest of the N announcements.
 *   usage: ros2_sensor_player_cyclone WAIT_S RECORDING_DIR ROS_PREFIX [RECORDING_DIR ROS_PREFIX]...
 * publishes on rt/ROS_PREFIX/sensing/lidar/concatenated/pointcloud and
 * rt/ROS_PREFIX/localization/kinematic_state (CYCLONEDDS_URI selects the XML config); exits 1 if
 * a writer has no reader after WAIT_S seconds. With BAD_INPUT=1 in the environment, half a period after
 * each vehicle's sixth sweep it also publishes what a faulty driver or localiser might: an
 * Odometry with a NaN position, one stamped 200 ms back, a cloud without x/y/z fields, one
 * stamped 200 ms back, and one whose header claims 10 M points. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dds/dds.h"
#include "nav_msgs.h"
#include "sensor_msgs.h"

#define MAX_VEHICLES 8
#define MAX_SWEEPS 512

typedef struct {
  long long start_ns;
  double x, y, heading;
  float* xyzi; /* 4 floats per point */
  unsigned points;
} Sweep;

typedef struct {
  long long period_ns;
  Sweep sweeps[MAX_SWEEPS];
  int n;
  dds_entity_t cloud_writer, odometry_writer;
} Vehicle;

/* A binary PCD file's x y z intensity (any other fields skipped); 0 on success. */
static int ReadPcd(const char* path, Sweep* s) {
  FILE* f = fopen(path, "rb");
  if (!f) return fprintf(stderr, "cannot open %s\n", path), 1;
  char line[1024], names[16][32];
  int sizes[16] = {0}, counts[16] = {0}, n_fields = 0, binary = 0;
  unsigned long points = 0;
  while (fgets(line, sizeof line, f)) {
    if (strncmp(line, "FIELDS", 6) == 0) {
      char* tok = strtok(line + 6, " \n");
      for (n_fields = 0; tok && n_fields < 16; tok = strtok(NULL, " \n")) snprintf(names[n_fields++], 32, "%s", tok);
    } else if (strncmp(line, "SIZE", 4) == 0) {
      char* tok = strtok(line + 4, " \n");
      for (int i = 0; tok && i < 16; tok = strtok(NULL, " \n")) sizes[i++] = atoi(tok);
    } else if (strncmp(line, "COUNT", 5) == 0) {
      char* tok = strtok(line + 5, " \n");
      for (int i = 0; tok && i < 16; tok = strtok(NULL, " \n")) counts[i++] = atoi(tok);
    } else if (strncmp(line, "POINTS", 6) == 0) {
      points = strtoul(line + 6, NULL, 10);
    } else if (strncmp(line, "DATA", 4) == 0) {
      binary = strstr(line, "binary") != NULL && strstr(line, "compressed") == NULL;
      break;
    }
  }
  int offset[4] = {-1, -1, -1, -1}, step = 0;
  const char* want[4] = {"x", "y", "z", "intensity"};
  for (int i = 0; i < n_fields; ++i) {
    for (int k = 0; k < 4; ++k)
      if (strcmp(names[i], want[k]) == 0 && sizes[i] == 4) offset[k] = step;
    step += sizes[i] * (counts[i] > 0 ? counts[i] : 1);
  }
  s->points = 0;
  s->xyzi = NULL;
  if (points == 0) return fclose(f), 0;
  if (!binary || offset[0] < 0 || offset[1] < 0 || offset[2] < 0 || offset[3] < 0 || points > 10000000ul)
    return fclose(f), fprintf(stderr, "%s: not a binary PCD with float x y z intensity\n", path), 1;
  unsigned char* raw = malloc(points * (size_t)step);
  s->xyzi = malloc(points * 4 * sizeof(float));
  if (!raw || !s->xyzi || fread(raw, (size_t)step, points, f) != points)
    return fclose(f), free(raw), fprintf(stderr, "%s: truncated\n", path), 1;
  for (unsigned long p = 0; p < points; ++p)
    for (int k = 0; k < 4; ++k) memcpy(&s->xyzi[p * 4 + k], raw + p * step + offset[k], 4);
  s->points = (unsigned)points;
  free(raw);
  fclose(f);
  return 0;
}

static int ReadRecording(const char* dir, Vehicle* v) {
  char path[4096], line[4096];
  snprintf(path, sizeof path, "%s/sweeps.txt", dir);
  FILE* f = fopen(path, "r");
  if (!f) return fprintf(stderr, "cannot open %s\n", path), 1;
  v->n = 0;
  v->period_ns = 0;
  while (fgets(line, sizeof line, f)) {
    long long period = 0;
    int frame = 0;
    char file[1024];
    Sweep s;
    if (sscanf(line, "period_ns %lld", &period) == 1) v->period_ns = period;
    if (sscanf(line, "sweep %d %lld %lf %lf %lf %1023s", &frame, &s.start_ns, &s.x, &s.y, &s.heading, file) == 6) {
      if (v->n == MAX_SWEEPS) return fclose(f), fprintf(stderr, "%s: more than %d sweeps\n", path, MAX_SWEEPS), 1;
      snprintf(path, sizeof path, "%s/%s", dir, file);
      if (ReadPcd(path, &s) != 0) return fclose(f), 1;
      v->sweeps[v->n++] = s;
    }
  }
  fclose(f);
  if (v->period_ns <= 0 || v->n == 0) return fprintf(stderr, "%s/sweeps.txt: no period or no sweeps\n", dir), 1;
  return 0;
}

/* The stamp offset: the whole second after (the latest player's) readiness, + 1 s. */
static long long SyncedOffset(void) {
  const char* dir = getenv("SYNC_DIR");
  const int players = getenv("SYNC_PLAYERS") != NULL ? atoi(getenv("SYNC_PLAYERS")) : 1;
  const long long ready = (long long)dds_time();
  if (dir == NULL) return (ready / 1000000000LL + 2) * 1000000000LL;
  char mine[4096], tmp[4200];
  snprintf(mine, sizeof mine, "%s/ready_cyclone_%d", dir, (int)getpid());
  snprintf(tmp, sizeof tmp, "%s.tmp", mine);
  FILE* f = fopen(tmp, "w");
  if (!f) return -1;
  fprintf(f, "%lld\n", ready);
  fclose(f);
  rename(tmp, mine);
  for (int tries = 0; tries < 6000; ++tries) {
    long long latest = 0;
    int seen = 0;
    DIR* d = opendir(dir);
    if (d) {
      struct dirent* e;
      while ((e = readdir(d)) != NULL) {
        if (strncmp(e->d_name, "ready_", 6) != 0 || strstr(e->d_name, ".tmp") != NULL) continue;
        char path[8192];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        FILE* r = fopen(path, "r");
        long long t = 0;
        if (r && fscanf(r, "%lld", &t) == 1) ++seen, latest = t > latest ? t : latest;
        if (r) fclose(r);
      }
      closedir(d);
    }
    if (seen >= players) return (latest / 1000000000LL + 2) * 1000000000LL;
    dds_sleepfor(DDS_MSECS(10));
  }
  return -1;
}

static builtin_interfaces_msg_dds__Time_ Stamp(long long ns) {
  builtin_interfaces_msg_dds__Time_ t;
  t.sec = (int32_t)(ns / 1000000000LL);
  t.nanosec = (uint32_t)(ns % 1000000000LL);
  return t;
}

static dds_entity_t Writer(dds_entity_t participant, const dds_topic_descriptor_t* desc, const char* prefix, const char* name) {
  char topic_name[512];
  snprintf(topic_name, sizeof topic_name, "rt%s/%s", prefix, name);
  const dds_entity_t topic = dds_create_topic(participant, desc, topic_name, NULL, NULL);
  if (topic < 0) return topic;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 5);
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(qos, 1, xcdr1);
  const dds_entity_t w = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  return w;
}

static int Matched(dds_entity_t writer) {
  dds_publication_matched_status_t st;
  return dds_get_publication_matched_status(writer, &st) == DDS_RETCODE_OK && st.current_count > 0;
}

int main(int argc, char** argv) {
  if (argc < 4 || (argc - 2) % 2 != 0 || (argc - 2) / 2 > MAX_VEHICLES) {
    fprintf(stderr, "usage: %s WAIT_S RECORDING_DIR ROS_PREFIX [RECORDING_DIR ROS_PREFIX]... (at most %d)\n", argv[0], MAX_VEHICLES);
    return 2;
  }
  const int n_vehicles = (argc - 2) / 2;
  static Vehicle vehicles[MAX_VEHICLES];
  const dds_entity_t participant = dds_create_participant(DDS_DOMAIN_DEFAULT, NULL, NULL);
  if (participant < 0) return fprintf(stderr, "participant: %s\n", dds_strretcode(participant)), 1;
  for (int v = 0; v < n_vehicles; ++v) {
    Vehicle* veh = &vehicles[v];
    if (ReadRecording(argv[2 + 2 * v], veh) != 0) return 1;
    const char* prefix = argv[3 + 2 * v];
    veh->cloud_writer = Writer(participant, &sensor_msgs_msg_dds__PointCloud2__desc, prefix, "sensing/lidar/concatenated/pointcloud");
    veh->odometry_writer = Writer(participant, &nav_msgs_msg_dds__Odometry__desc, prefix, "localization/kinematic_state");
    if (veh->cloud_writer < 0 || veh->odometry_writer < 0) return fprintf(stderr, "writer for %s failed\n", prefix), 1;
  }
  const dds_time_t wait_end = dds_time() + (dds_time_t)(atof(argv[1]) * 1e9);
  for (;;) {
    int all = 1;
    for (int v = 0; v < n_vehicles; ++v) all &= Matched(vehicles[v].cloud_writer) && Matched(vehicles[v].odometry_writer);
    if (all) break;
    if (dds_time() > wait_end) return fprintf(stderr, "player: a writer has no reader after %s s\n", argv[1]), 1;
    dds_sleepfor(DDS_MSECS(50));
  }
  /* The readers' side of discovery settles too before the first sample (best effort: no resend). */
  const long long offset = SyncedOffset();
  if (offset < 0) return fprintf(stderr, "player: the other players never got ready\n"), 1;
  printf("offset_ns %lld\n", offset);
  fflush(stdout);
  int next[MAX_VEHICLES] = {0};
  long clouds = 0, poses = 0, bad = 0;
  const int bad_input = getenv("BAD_INPUT") != NULL && strcmp(getenv("BAD_INPUT"), "1") == 0;
  for (;;) {
    int v_next = -1;
    long long t_next = 0;
    for (int v = 0; v < n_vehicles; ++v) {
      if (next[v] == vehicles[v].n) continue;
      const long long t = vehicles[v].sweeps[next[v]].start_ns + offset + vehicles[v].period_ns;
      if (v_next < 0 || t < t_next) v_next = v, t_next = t;
    }
    if (v_next < 0) break;
    const dds_time_t now = dds_time();
    if (t_next > now) dds_sleepfor(t_next - now);
    Vehicle* veh = &vehicles[v_next];
    const Sweep* s = &veh->sweeps[next[v_next]++];
    const long long stamp = s->start_ns + offset;

    nav_msgs_msg_dds__Odometry_ odo;
    memset(&odo, 0, sizeof odo);
    odo.header.stamp = Stamp(stamp);
    odo.header.frame_id = "map";
    odo.child_frame_id = "base_link";
    odo.pose.pose.position.x = s->x;
    odo.pose.pose.position.y = s->y;
    odo.pose.pose.orientation.z = sin(s->heading / 2);
    odo.pose.pose.orientation.w = cos(s->heading / 2);
    if (dds_write(veh->odometry_writer, &odo) < 0) return fprintf(stderr, "odometry write failed\n"), 1;
    ++poses;

    sensor_msgs_msg_dds__PointField_ fields[4];
    const char* names[4] = {"x", "y", "z", "intensity"};
    for (int k = 0; k < 4; ++k) {
      fields[k].name = (char*)names[k];
      fields[k].offset = (uint32_t)(4 * k);
      fields[k].datatype = sensor_msgs_msg_PointField_Constants_FLOAT32;
      fields[k].count = 1;
    }
    sensor_msgs_msg_dds__PointCloud2_ cloud;
    memset(&cloud, 0, sizeof cloud);
    cloud.header.stamp = Stamp(stamp);
    cloud.header.frame_id = "base_link";
    cloud.height = 1;
    cloud.width = s->points;
    cloud.fields._buffer = fields;
    cloud.fields._length = cloud.fields._maximum = 4;
    cloud.point_step = 16;
    cloud.row_step = 16 * s->points;
    cloud.data._buffer = (uint8_t*)s->xyzi;
    cloud.data._length = cloud.data._maximum = 16 * s->points;
    cloud.is_dense = 1;
    if (dds_write(veh->cloud_writer, &cloud) < 0) return fprintf(stderr, "cloud write failed\n"), 1;
    ++clouds;
    if (bad_input && next[v_next] == 6) {
      dds_sleepfor(veh->period_ns / 2); /* between two sweeps, as a faulty driver would */
      odo.pose.pose.position.x = NAN;
      odo.header.stamp = Stamp(stamp + veh->period_ns / 2);
      dds_write(veh->odometry_writer, &odo);
      odo.pose.pose.position.x = s->x;
      odo.header.stamp = Stamp(stamp - 2 * veh->period_ns);
      dds_write(veh->odometry_writer, &odo);
      cloud.header.stamp = Stamp(stamp - 2 * veh->period_ns);
      dds_write(veh->cloud_writer, &cloud); /* out of order */
      cloud.header.stamp = Stamp(stamp + veh->period_ns / 2);
      const char* wrong[4] = {"a", "b", "c", "intensity"};
      for (int k = 0; k < 4; ++k) fields[k].name = (char*)wrong[k];
      dds_write(veh->cloud_writer, &cloud); /* no x y z */
      for (int k = 0; k < 4; ++k) fields[k].name = (char*)names[k];
      cloud.width = 10000000u; /* the header lies: 10 M points, a few bytes of data */
      cloud.row_step = 16u * cloud.width;
      cloud.data._length = cloud.data._maximum = 16;
      dds_write(veh->cloud_writer, &cloud);
      bad += 5;
    }
  }
  dds_sleepfor(DDS_SECS(1)); /* best effort: let the last samples leave before the writers go */
  printf("player: %ld clouds, %ld poses, %ld bad samples\n", clouds, poses, bad);
  dds_delete(participant);
  return 0;
}
