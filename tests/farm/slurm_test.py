#!/usr/bin/env python3
"""farm/illum-farm on a real SLURM cluster of one node, started here.

Starts munged, slurmctld and slurmd on this machine (a generated munge key
and slurm.conf in a temporary folder, their own ports and sockets, nothing
of the system's touched), submits
  1. a tiled render (4 tiles as a job array, then the merge job), and
  2. a 4-frame range (4 scene files with the camera moving),
waits for them (bounded), checks every job ended COMPLETED, and holds the
merged image and each frame against a single-process `illum render` of the
same scene, bit for bit (idiff threshold 0). The daemons are stopped
afterwards, also on failure or Ctrl-C.

Without SLURM or munge: under CI (CI=true) a failure; elsewhere a loud
warning and exit code 77 (ctest: skipped).

Usage: slurm_test.py ILLUM_CLI SOURCE_DIR
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

CLI, SOURCE = os.path.abspath(sys.argv[1]), sys.argv[2]
FARM = os.path.join(SOURCE, "farm", "illum-farm")
UNDER_CI = os.environ.get("CI", "") in ("true", "1")
SKIP = 77
START_TIMEOUT = 90     # seconds for the node to become idle
JOB_TIMEOUT = 600      # seconds for all jobs

TOOLS = ["munged", "slurmctld", "slurmd", "sbatch", "squeue", "scontrol", "sinfo", "idiff"]


def missing(message):
    if UNDER_CI:
        print("FAILED (CI=true): " + message)
        sys.exit(1)
    bar = "!" * 78
    print("%s\nWARNING: farm.slurm NOT RUN: %s\n(.ci/install_deps.sh installs slurm-wlm and munge)\n%s" %
          (bar, message, bar))
    sys.exit(SKIP)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    """munged + slurmctld + slurmd in `root`, for this user."""

    def __init__(self, root):
        self.root = root
        self.procs = []
        self.env = dict(without_pyenv(os.environ), SLURM_CONF=os.path.join(root, "slurm.conf"))

    def path(self, *parts):
        return os.path.join(self.root, *parts)

    def start(self):
        for d in ("state", "spool", "log", "munge"):
            os.makedirs(self.path(d), exist_ok=True)
        os.chmod(self.path("munge"), 0o700)
        self.start_munge()
        self.write_conf()
        self.spawn("slurmctld", ["slurmctld", "-D", "-f", self.env["SLURM_CONF"]])
        self.spawn("slurmd", ["slurmd", "-D", "-f", self.env["SLURM_CONF"], "-N", self.node])
        self.wait_idle()

    def spawn(self, name, args):
        log = open(self.path("log", name + ".out"), "w")
        self.procs.append((name, subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                                  start_new_session=True)))

    def start_munge(self):
        key = self.path("munge", "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o400)
        self.socket = self.path("munge", "munge.socket")
        args = ["munged", "--foreground", "--key-file", key, "--socket", self.socket,
                "--pid-file", self.path("munge", "munged.pid"), "--log-file", self.path("log", "munged.log"),
                "--seed-file", self.path("munge", "munged.seed")]
        if os.geteuid() == 0:
            args.append("--force")  # munged refuses root without it
        self.spawn("munged", args)
        for _ in range(100):
            if os.path.exists(self.socket):
                return
            self.check_alive()
            time.sleep(0.1)
        raise RuntimeError("munged did not create its socket")

    def write_conf(self):
        # The node as slurmd sees it (CPUs, memory), so it is not drained for
        # a mismatch.
        node_line = subprocess.run(["slurmd", "-C"], capture_output=True, text=True, check=True).stdout
        node_line = next(l for l in node_line.splitlines() if l.startswith("NodeName="))
        fields = dict(f.split("=", 1) for f in node_line.split())
        self.node = fields["NodeName"]
        user = subprocess.run(["id", "-un"], capture_output=True, text=True, check=True).stdout.strip()
        conf = {
            "ClusterName": "illumtest",
            "SlurmctldHost": "%s(127.0.0.1)" % self.node,
            "SlurmUser": user,
            "SlurmdUser": user,
            "SlurmctldPort": free_port(),
            "SlurmdPort": free_port(),
            "AuthType": "auth/munge",
            "AuthInfo": "socket=" + self.socket,
            "CredType": "cred/munge",
            "StateSaveLocation": self.path("state"),
            "SlurmdSpoolDir": self.path("spool"),
            "SlurmctldPidFile": self.path("slurmctld.pid"),
            "SlurmdPidFile": self.path("slurmd.pid"),
            "SlurmctldLogFile": self.path("log", "slurmctld.log"),
            "SlurmdLogFile": self.path("log", "slurmd.log"),
            "SlurmctldDebug": "info",
            "SlurmdDebug": "info",
            "ProctrackType": "proctrack/linuxproc",
            "TaskPlugin": "task/none",
            "JobAcctGatherType": "jobacct_gather/none",
            "AccountingStorageType": "accounting_storage/none",
            "JobCompType": "jobcomp/none",
            "MpiDefault": "none",
            "SchedulerType": "sched/backfill",
            "SelectType": "select/cons_tres",
            "SelectTypeParameters": "CR_CPU",
            "ReturnToService": 2,
            "MinJobAge": 3600,  # finished jobs stay visible to scontrol
            "SlurmdParameters": "config_overrides",
        }
        lines = ["%s=%s" % kv for kv in conf.items()]
        lines.append("NodeName=%s NodeAddr=127.0.0.1 CPUs=%s RealMemory=%s State=UNKNOWN" %
                     (self.node, fields["CPUs"], fields.get("RealMemory", "1")))
        lines.append("PartitionName=illum Nodes=%s Default=YES MaxTime=INFINITE State=UP" % self.node)
        with open(self.env["SLURM_CONF"], "w") as f:
            f.write("\n".join(lines) + "\n")

    def check_alive(self):
        for name, p in self.procs:
            if p.poll() is not None:
                raise RuntimeError("%s exited with status %d" % (name, p.returncode))

    def run(self, args, **kw):
        return subprocess.run(args, capture_output=True, text=True, env=self.env, **kw)

    def wait_idle(self):
        deadline = time.time() + START_TIMEOUT
        state = ""
        while time.time() < deadline:
            self.check_alive()
            p = self.run(["sinfo", "-h", "-N", "-o", "%T"])
            state = p.stdout.strip()
            if p.returncode == 0 and state in ("idle", "mixed", "allocated"):
                return
            time.sleep(0.5)
        raise RuntimeError("the node did not become idle within %d s (sinfo: %r)" % (START_TIMEOUT, state))

    def wait_jobs(self, ids, deadline):
        while time.time() < deadline:
            self.check_alive()
            p = self.run(["squeue", "-h", "-j", ",".join(ids), "-o", "%i %T"])
            if p.returncode == 0 and not p.stdout.strip():
                return
            time.sleep(1)
        raise RuntimeError("jobs %s did not finish within %d s:\n%s" % (ids, JOB_TIMEOUT, p.stdout))

    def job_states(self, job):
        p = self.run(["scontrol", "-o", "show", "job", job])
        states = []
        for line in p.stdout.splitlines():
            f = dict(x.split("=", 1) for x in line.split() if "=" in x)
            states.append((f.get("JobId"), f.get("ArrayTaskId", "-"), f.get("JobState"), f.get("ExitCode")))
        return states

    def stop(self):
        if not self.procs:
            return
        self.run(["scancel", "--user", str(os.getuid())])
        for name, p in reversed(self.procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for name, p in reversed(self.procs):
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        self.procs = []

    def dump_logs(self):
        for name in sorted(os.listdir(self.path("log"))):
            with open(self.path("log", name), errors="replace") as f:
                text = f.read()
            print("---- %s (last lines)\n%s" % (name, "\n".join(text.splitlines()[-25:])))


def same(a, b, what, failures):
    p = subprocess.run(["idiff", "-fail", "0", "-warn", "0", a, b], capture_output=True, text=True)
    if p.returncode != 0:
        failures.append("%s: %s differs from %s\n%s" % (what, b, a, p.stdout))
    else:
        print("  ok  %s" % what)


def frame_scenes(work):
    """Four frames of the mirror scene, the camera moving along x."""
    with open(os.path.join(SOURCE, "tests", "scenes", "raytrace_mirror.json")) as f:
        scene = json.load(f)
    paths = []
    for frame in range(1, 5):
        s = json.loads(json.dumps(scene))
        cam = s["camera"]
        cam["position"][0] += 0.25 * (frame - 1)
        path = os.path.join(work, "frames", "scene_%04d.json" % frame)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            json.dump(s, f)
        paths.append(path)
    return paths


def submit(cluster, args):
    p = cluster.run([FARM] + args)
    if p.returncode != 0:
        raise RuntimeError("illum-farm %s failed: %s" % (" ".join(args), p.stderr))
    return dict(line.split() for line in p.stdout.splitlines())


def without_pyenv(env):
    """The environment minus a pyenv interpreter's folders: Blender takes the
    first python3.x on PATH as its Python home, and a pyenv one (the
    interpreter running this test, here) lacks the system's numpy."""
    root = env.get("PYENV_ROOT", "/.pyenv/")
    out = {k: v for k, v in env.items() if not k.startswith("PYENV") and not k.startswith("_PYENV")}
    out["PATH"] = os.pathsep.join(p for p in env.get("PATH", "").split(os.pathsep) if root not in p)
    return out


def make_blend(work):
    """The animation of tests/blender/test_animation.py saved as a .blend
    (ray tracing), or None (with a warning; a failure under CI) without
    Blender or the staged add-on."""
    scripts = os.environ.get("ILLUM_ADDON_SCRIPTS", "")
    if not shutil.which("blender") or not os.path.isdir(os.path.join(scripts, "addons", "illum")):
        message = "blender or the staged add-on (ILLUM_ADDON_SCRIPTS) is missing: the Blender frames are not run"
        if UNDER_CI:
            raise RuntimeError(message)
        print("WARNING: " + message)
        return None
    blend = os.path.join(work, "animation.blend")
    tests = os.path.join(SOURCE, "tests", "blender")
    expr = ("import sys; sys.path.insert(0, %r); import bpy; import test_animation as A; "
            "A.build_animation('RAYTRACE'); bpy.ops.wm.save_as_mainfile(filepath=%r)" % (tests, blend))
    env = dict(without_pyenv(os.environ), ILLUM_TEST_OUT=work)
    p = subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python-expr", expr],
                       env=env, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("making the .blend failed:\n" + p.stdout[-3000:] + p.stderr[-3000:])
    return blend


def blender_frame_args(blend, out_pattern, frame):
    return ["blender", "-b", blend, "--addons", "illum", "-E", "ILLUM", "-o", out_pattern, "-F", "OPEN_EXR",
            "-f", str(frame)]


def check_blender_frames(cluster, work, blend, failures):
    """Each frame SLURM rendered with Blender equals the same command run here."""
    previous = None
    for frame in (1, 2):
        ref_pattern = os.path.join(work, "blend_ref_####")
        subprocess.run(blender_frame_args(blend, ref_pattern, frame), env=cluster.env, check=True, capture_output=True)
        ref = os.path.join(work, "blend_ref_%04d.exr" % frame)
        out = os.path.join(work, "out", "blend_%04d.exr" % frame)
        if not os.path.exists(out):
            failures.append("no Blender frame %s" % out)
            continue
        same(ref, out, "Blender frame %d rendered by SLURM" % frame, failures)
        if previous and subprocess.run(["idiff", "-fail", "0", "-warn", "0", previous, ref],
                                       capture_output=True).returncode == 0:
            failures.append("Blender frames 1 and 2 are the same image: the camera did not move")
        previous = ref


def check_completed(cluster, ids, failures):
    for job in ids:
        for jid, task, state, code in cluster.job_states(job):
            if state != "COMPLETED":
                failures.append("job %s task %s ended %s (exit %s)" % (jid, task, state, code))


def main():
    lacking = [t for t in TOOLS if shutil.which(t) is None]
    if lacking:
        missing("not installed: " + ", ".join(lacking))
    work = tempfile.mkdtemp(prefix="illum_slurm_")
    cluster = Cluster(work)
    failures = []

    def on_signal(signum, _frame):
        raise KeyboardInterrupt("signal %d" % signum)

    signal.signal(signal.SIGTERM, on_signal)
    t0 = time.time()
    try:
        cluster.start()
    except BaseException as e:  # also Ctrl-C: the daemons started so far are stopped
        cluster.stop()
        if isinstance(e, Exception):
            cluster.dump_logs()
            missing("SLURM did not start on this machine: %s (logs above; left %s)" % (e, work))
        raise
    try:
        print("one-node cluster up in %.1f s (node %s)" % (time.time() - t0, cluster.node))
        env = dict(cluster.env, ILLUM=CLI)
        cluster.env = env
        scene = os.path.join(SOURCE, "tests", "scenes", "raytrace_phong_shadows.json")
        tiled = os.path.join(work, "out", "tiled.exr")
        os.makedirs(os.path.dirname(tiled))
        t1 = time.time()
        tile_jobs = submit(cluster, ["tiles", scene, "4", tiled])
        scenes = frame_scenes(work)
        frame_jobs = submit(cluster, ["frames", os.path.join(work, "frames", "scene_####.json"), "1", "4",
                                      os.path.join(work, "out", "frame_####.exr")])
        blend = make_blend(work)
        blender_jobs = {}
        if blend:
            cluster.env["BLENDER_USER_SCRIPTS"] = os.environ["ILLUM_ADDON_SCRIPTS"]
            blender_jobs = submit(cluster, ["blender", blend, "1", "2", os.path.join(work, "out", "blend_####"),
                                            "--", "--addons", "illum"])
        ids = list(tile_jobs.values()) + list(frame_jobs.values()) + list(blender_jobs.values())
        print("submitted: tiles %s, frames %s, blender frames %s" % (tile_jobs, frame_jobs, blender_jobs))
        cluster.wait_jobs(ids, time.time() + JOB_TIMEOUT)
        print("all jobs done in %.1f s" % (time.time() - t1))
        check_completed(cluster, ids, failures)

        full = os.path.join(work, "single.exr")
        subprocess.run([CLI, "render", scene, "-q", "-o", full], check=True)
        if os.path.exists(tiled):
            same(full, tiled, "4 tiles rendered by SLURM, merged by SLURM", failures)
        else:
            failures.append("no merged image %s" % tiled)
        for frame, path in enumerate(scenes, start=1):
            ref = os.path.join(work, "single_%04d.exr" % frame)
            subprocess.run([CLI, "render", path, "-q", "-o", ref], check=True)
            out = os.path.join(work, "out", "frame_%04d.exr" % frame)
            if os.path.exists(out):
                same(ref, out, "frame %d rendered by SLURM" % frame, failures)
                if frame > 1 and subprocess.run(["idiff", "-fail", "0", "-warn", "0", previous, ref],
                                                capture_output=True).returncode == 0:
                    failures.append("frames %d and %d are the same image: the camera did not move" %
                                    (frame - 1, frame))
                previous = ref
            else:
                failures.append("no frame %s" % out)
        if blend:
            check_blender_frames(cluster, work, blend, failures)
        if failures:
            cluster.dump_logs()
    except BaseException as e:
        failures.append("%s: %s" % (type(e).__name__, e))
        try:
            cluster.dump_logs()
        except OSError:
            pass
    finally:
        cluster.stop()
        if not failures:
            shutil.rmtree(work, ignore_errors=True)
        else:
            print("left %s for inspection" % work)
    if failures:
        print("FAILED:\n" + "\n".join(failures))
        return 1
    print("SLURM tiles and frames equal the single-process renders bit for bit")
    return 0


if __name__ == "__main__":
    sys.exit(main())
