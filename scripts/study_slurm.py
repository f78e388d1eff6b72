"""The study's SLURM backend (scripts/study.py --backend slurm): the same runs, markers, CSVs,
checkpoints and report as the local runner, with SLURM running the runs.

A submission writes one job array per resource shape (CPUs from the run's `threads`, memory from
its replay buffer) under WORK/slurm/: a JSON file describing each element's run (its settings,
binary and identity, exactly what the local runner would run) and the batch script, which calls
`study.py --slurm-element SPEC INDEX`. The element decides from the run's markers as the local
runner does (done: nothing to do; a matching start marker and checkpoint: resume; else start),
runs e2dc_train, and writes the done or failed marker.

Stops are not losses: a SIGTERM to the element (SLURM's --signal before the time limit, `scancel
--signal=TERM`, preemption) is passed on to e2dc_train, which writes its checkpoint and exits with
status 3; the element then asks SLURM to requeue it (`scontrol requeue`), and the requeued element
resumes from that checkpoint, bit for bit.

What runs where is SLURM's word: squeue for pending and running elements, `scontrol show job` for
the state of ended ones (and sacct when the cluster keeps accounting), the markers for done and
failed runs.
"""
import json
import os
import shlex
import signal
import subprocess
import sys
import time

SLURM_DIR = "slurm"
JOBS_FILE = "jobs.json"
SIGNAL_LEAD_S = 300  # with a time limit: SIGTERM this long before it (a large checkpoint's write)


def jobs_path(work):
    return os.path.join(work, SLURM_DIR, JOBS_FILE)


def load_jobs(work):
    try:
        with open(jobs_path(work)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def save_jobs(work, jobs):
    path = jobs_path(work)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path + ".tmp", "w") as f:
        json.dump(jobs, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(path + ".tmp", path)


def slurm_command(args):
    """Runs a SLURM client command; its stdout, or None with a message when it failed."""
    try:
        p = subprocess.run(args, capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as e:
        return None, "%s: %s" % (args[0], e)
    if p.returncode != 0:
        return None, "%s: %s" % (" ".join(args[:2]), (p.stderr or p.stdout).strip())
    return p.stdout, None


def queue_states(job_ids):
    """{'ARRAY_INDEX': state} of the elements SLURM still holds (pending, running, requeued...)."""
    if not job_ids:
        return {}
    out, err = slurm_command(["squeue", "-h", "-r", "-o", "%i|%T", "-j",
                              ",".join(sorted(set(job_ids)))])
    if out is None:
        # squeue refuses ids it no longer knows of: ask one by one.
        states = {}
        if len(set(job_ids)) > 1:
            for j in sorted(set(job_ids)):
                states.update(queue_states([j]))
        return states
    states = {}
    for line in out.splitlines():
        job, _, state = line.strip().partition("|")
        if job:
            states[job] = state
    return states


def ended_state(job):
    """SLURM's state and exit code of an element that left the queue, e.g. ('FAILED', '1:0'),
    from sacct when the cluster keeps accounting, else from `scontrol show job` (which knows a
    job for MinJobAge after it ended); (None, None) when neither knows."""
    out, _ = slurm_command(["sacct", "-n", "-P", "-X", "-o", "State,ExitCode", "-j", job])
    if out and out.strip():
        state, _, code = out.strip().splitlines()[-1].partition("|")
        return state.split()[0], code
    out, _ = slurm_command(["scontrol", "show", "job", "-o", job])
    if out:
        fields = dict(kv.split("=", 1) for kv in out.split() if "=" in kv)
        return fields.get("JobState"), fields.get("ExitCode")
    return None, None


def resources(run, train, task_info):
    """(cpus, memory in MiB) for a run: its threads; its replay buffer, which holds
    replay_capacity transitions (observation and next observation, action, reward, terminal as
    floats) from the start, plus a checkpoint being written (the transitions it has then, at most
    the run's steps) and 512 MiB for the networks, the batches and the program."""
    p = subprocess.run(run.base_command(train) + ["--print-settings"], capture_output=True,
                       text=True)
    settings = dict(line.split(": ", 1) for line in p.stdout.splitlines() if ": " in line)
    threads = settings.get("threads", "1")
    if not threads.isdigit() or int(threads) < 1:
        raise ValueError("%s %s seed %d: threads is '%s'; a SLURM run needs a number of threads "
                         "(--set threads=N), which becomes its --cpus-per-task" % (
                             run.task, run.label, run.seed, threads))
    obs, act = 64, 16
    if task_info:
        q = subprocess.run([task_info, "--task", run.task], capture_output=True, text=True)
        info = dict(line.split(None, 1) for line in q.stdout.splitlines() if len(line.split()) > 1)
        obs, act = int(info.get("obs_dim", obs)), int(info.get("act_dim", act))
    capacity = int(settings.get("replay_capacity", "1000000"))
    saved = min(capacity, int(settings.get("steps", "1000000")))
    per_transition = (2 * obs + act + 2) * 4
    mem_mb = int((capacity + saved) * per_transition / 2 ** 20) + 512
    return int(threads), mem_mb


def spec_of(run, train):
    return {"key": run.key, "work": run.work, "source": run.source, "preset": run.preset,
        "task": run.task, "variant": run.variant, "seed": run.seed, "tag": run.tag,
        "settings": run.settings, "train": train, "identity": run.identity}


def batch_script(spec_path, count, cpus, mem_mb, args, log_dir, study_py):
    lines = ["#!/bin/bash",
             "#SBATCH --job-name=%s" % args.slurm_job_name,
             "#SBATCH --array=0-%d" % (count - 1),
             "#SBATCH --cpus-per-task=%d" % cpus,
             "#SBATCH --mem=%dM" % mem_mb,
             "#SBATCH --output=%s/%%A_%%a.out" % log_dir,
             "#SBATCH --open-mode=append",
             "#SBATCH --requeue"]
    if args.partition:
        lines.append("#SBATCH --partition=%s" % args.partition)
    if args.account:
        lines.append("#SBATCH --account=%s" % args.account)
    if args.time:
        lines.append("#SBATCH --time=%s" % args.time)
        lines.append("#SBATCH --signal=B:TERM@%d" % args.signal_lead)
    for extra in args.sbatch_arg:
        lines.append("#SBATCH %s" % extra)
    lines += ["# One element per run: " + spec_path,
              "exec /usr/bin/python3 %s --slurm-element %s \"$SLURM_ARRAY_TASK_ID\"" % (
                  shlex.quote(study_py), shlex.quote(spec_path)), ""]
    return "\n".join(lines)


def submit(runs, train, task_info, args, work, study_py, say):
    """Submits the runs that are neither done nor held by SLURM; one array per resource shape.
    Returns False when a submission failed."""
    jobs = load_jobs(work)
    held = queue_states([j["job"].split("_")[0] for j in jobs.values()])
    todo = []
    for r in runs:
        if r.state in ("done", "stale", "failed"):
            continue
        known = jobs.get(r.key)
        if known and known["job"] in held:
            say(r, "already in SLURM's queue as %s (%s)" % (known["job"], held[known["job"]]))
            r.state = "queued"
            continue
        todo.append(r)
    shapes = {}
    for r in todo:
        try:
            shapes.setdefault(resources(r, train, task_info), []).append(r)
        except ValueError as e:
            sys.exit("study: %s" % e)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    folder = os.path.join(work, SLURM_DIR)
    os.makedirs(folder, exist_ok=True)
    ok = True
    for n, ((cpus, mem_mb), group) in enumerate(sorted(shapes.items())):
        base = os.path.join(folder, "array-%s-%d" % (stamp, n))
        with open(base + ".json", "w") as f:
            json.dump({"runs": [spec_of(r, train) for r in group]}, f, indent=1)
            f.write("\n")
        with open(base + ".sh", "w") as f:
            f.write(batch_script(base + ".json", len(group), cpus, mem_mb, args, folder,
                                 study_py))
        out, err = slurm_command(["sbatch", "--parsable", base + ".sh"])
        if out is None:
            print("study: sbatch %s failed: %s" % (base + ".sh", err), flush=True)
            ok = False
            continue
        array = out.strip().split(";")[0]
        print("study: submitted job array %s: %d run(s), %d CPU(s) and %d MiB each (%s)" % (
            array, len(group), cpus, mem_mb, base + ".sh"), flush=True)
        for i, r in enumerate(group):
            jobs[r.key] = {"job": "%s_%d" % (array, i), "spec": base + ".json", "index": i,
                           "submitted": time.time()}
            r.state = "queued"
        save_jobs(work, jobs)
    return ok


def status(runs, work):
    """Each run's state: done, failed (with its log), pending, running, or what SLURM last said
    of it; and the counts."""
    jobs = load_jobs(work)
    held = queue_states([j["job"].split("_")[0] for j in jobs.values()])
    lines, counts = [], {}
    for r in runs:
        job = jobs.get(r.key, {}).get("job")
        if r.state in ("done", "stale"):
            what = r.state
        elif job in held:
            what = held[job].lower()
        elif os.path.exists(r.failed):
            with open(r.failed) as f:
                m = json.load(f)
            what = "failed (exit %s; log %s)" % (m.get("exit_status"), m.get("log"))
        elif job:
            state, code = ended_state(job)
            what = "ended %s (exit %s) without a result" % (state, code) if state else (
                "not in SLURM's queue, no result")
        else:
            what = "not submitted"
        counts[what.split(" ")[0]] = counts.get(what.split(" ")[0], 0) + 1
        lines.append("%s %s seed %d: %s%s" % (r.task, r.label, r.seed, what,
                                               " [%s]" % job if job else ""))
    summary = ", ".join("%d %s" % (v, k) for k, v in sorted(counts.items()))
    return lines, summary


def wait(runs, work, poll_s=5.0, on_poll=None):
    """Until none of the runs' elements is pending or running in SLURM."""
    jobs = load_jobs(work)
    ids = [jobs[r.key]["job"] for r in runs if r.key in jobs]
    while True:
        held = queue_states([j.split("_")[0] for j in ids])
        if not any(j in held for j in ids):
            return
        if on_poll:
            on_poll(held)
        time.sleep(poll_s)


def element(spec_path, index, make_run, classify, execute, forward):
    """One array element: the run of SPEC's entry INDEX, as the local runner runs it (make_run,
    classify and execute are the runner's; forward passes a signal on to its e2dc_train);
    stopped by SIGTERM, it requeues itself."""
    with open(spec_path) as f:
        spec = json.load(f)["runs"][index]
    run = make_run(spec)
    run.identity = spec["identity"]
    note = classify(run, False)
    job = os.environ.get("SLURM_ARRAY_JOB_ID", os.environ.get("SLURM_JOB_ID", "?"))
    task = os.environ.get("SLURM_ARRAY_TASK_ID")
    job_name = "%s_%s" % (job, task) if task is not None else job

    def say(what, r):
        print("study element %s: %s %s seed %d: %s" % (job_name, r.task, r.label, r.seed, what),
              flush=True)

    if note:
        say(note, run)
    stop = {"signal": None}

    def on_term(sig, frame):
        stop["signal"] = sig
        forward(signal.SIGTERM, frame)

    signal.signal(signal.SIGTERM, on_term)
    signal.signal(signal.SIGUSR1, on_term)
    ok = execute(run, spec["train"], say, None)
    if run.state == "stopped" or (stop["signal"] and not ok):
        if task is not None or "SLURM_JOB_ID" in os.environ:
            out, err = slurm_command(["scontrol", "requeue", job_name])
            say("requeued to resume from its checkpoint" if out is not None else
                "not requeued (%s)" % err, run)
        return 0
    return 0 if ok else 1
