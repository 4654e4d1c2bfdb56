"""
No slower than the baseline: each workload of this tree against commit BASELINE, same run.

The requirement (the cores' refactor, two path models folded into one): for each workload the
new code is at least as fast as the old, within 5 %.  The old code is commit ``BASELINE``
(5aba929, the commit before the change; ``DRAGON_BASELINE`` names another), built once beside
the workspace and cached by its commit (``baseline_tree``: a temporary git worktree, the
Makefile's colcon build with this venv, ``build/baseline-<sha>/``).  The new code is this
working tree's install (``make bench`` runs ``make setup`` first).

Timed in rounds, each round one sample of each tree (ABBA order over the rounds), every timed
process on the CPU that was idlest at the start (``idle_cpus``):
  * whole processes ``dragon_answer q1 ... q5 --out TMP --overwrite``, the two trees' runs of a
    round at once on that CPU (``run_together``): the tree's own installed executable in the
    tree's environment (``baseline_tree.tree_env``: the same variables, each pointing into its
    own install), bash and ros2_run left out of both;
  * the core workloads (``core_workloads.WORKLOADS``: the contest table 224 x 301, the
    turnaround table 224 x 201, the coil-in limit, the pitch search, the head-speed search, a
    10,000-vertex route, one frame of 224 handles on it, the path head speed on the README's
    circle), each tree in its own worker process (three generations of them, ``Workers``),
    each sample the best of enough calls to last ``SAMPLE_S``, the two trees' samples of a
    round at once on that CPU (``Workers.time_together``).
Checked: the printed lines of every question equal (the timing line left out), each core
result equal within ``TOLERANCE`` (1e-9, in the results' SI units), and every module imported
from the tree under test.  Verdict: the median over the rounds of new / old in CPU time <=
``LIMIT`` (1.05) for each (``Item``: why; the ratio of each tree's best and of the best wall
times are printed beside it); a workload over it is timed again for as many rounds and judged
on all of them (a burst of load does not come back in the same place, a slower code
does).  Exit status 1 on a miss, a difference or a failure.  Both trees being the same code
today, the ratios are 1.00 within the noise: docs/performance.md has their spread over
repeated runs, idle and with one core loaded, against the 5 % this must resolve.  What it
catches: any workload more than 5 % slower than at the baseline, e.g. the merged path model
costing a frame 6 % more.
Run: make bench, or scripts/ros_env.sh python benchmarks/bench_baseline.py [--rounds N]
"""

import argparse
import json
import math
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import baseline_tree
from core_workloads import WORKLOADS
import numpy as np
from yardsticks import idle_cpus

BASELINE = os.environ.get('DRAGON_BASELINE', '5aba929')
LIMIT = 1.05
TOLERANCE = 1e-9
QUESTIONS = ('q1', 'q2', 'q3', 'q4', 'q5')
#: Rounds of every question; of each core workload as many as fit in CORE_BUDGET_S of its
#: calls per tree, at least 2 and at most CORE_ROUNDS.
ROUNDS = 7
CORE_ROUNDS = 9
CORE_BUDGET_S = 4.0
#: Fresh worker processes per tree over which the core rounds are spread (``Workers``).
GENERATIONS = 3
#: Each core sample repeats its call until it lasts at least this long (s).
SAMPLE_S = 0.1
WORKER = str(baseline_tree.ROOT / 'benchmarks' / 'core_workloads.py')


def answer_lines(text):
    """Return the printed answer lines, without the timing line ('    0.27 s; wrote ...')."""
    return [line for line in text.splitlines() if not line.startswith('    ')]


def on_cpu(cpu):
    """Return a Popen preexec_fn putting the child on ``cpu`` alone."""
    return lambda: os.sched_setaffinity(0, {cpu})


def run_question(exe, question, out, env, cpu):
    """Run one question to its exit; return its answer lines; a failure raises."""
    done = subprocess.run([str(exe), question, '--out', out, '--overwrite'], env=env,
                          capture_output=True, text=True, stdin=subprocess.DEVNULL,
                          preexec_fn=on_cpu(cpu))
    if done.returncode != 0:
        raise RuntimeError('%s %s exited with %d: %s' % (exe, question, done.returncode,
                                                         done.stderr.strip()[-2000:]))
    return answer_lines(done.stdout)


class Item:
    """
    One timed workload: ``pair(trees)`` times both at once, {tree: (CPU s, wall s)}, a round.

    The verdict is the median over the rounds of new / old, both CPU times of one round.  CPU
    time, because the time slices other processes take of a shared core would count in a wall
    time; a round's pair, because the two run at once on one CPU, so a slower stretch of the
    machine (another session's tests, a busier host) hits both alike; the median, because
    whatever still hits one of a pair only is an outlier of it.
    The best times of each tree (whose ratio one lucky sample moves: up to 9 % here) and the
    ratio of the best wall times are printed beside it.  The cores are single-threaded numpy
    and the questions start, compute and write: their CPU time is their cost.
    """

    def __init__(self, kind, name, pair, rounds, first=None, note=''):
        self.kind, self.name, self.pair, self.rounds, self.note = kind, name, pair, rounds, note
        self.pairs = [first] if first else []

    @property
    def count(self):
        return len(self.pairs)

    def best(self, tree, clock=0):
        return min(pair[tree][clock] for pair in self.pairs)

    def best_ratio(self, clock=0):
        return self.best('new', clock) / self.best('old', clock)

    def ratio(self):
        """Return the verdict: the median of the rounds' new / old CPU times."""
        return statistics.median(p['new'][0] / p['old'][0] for p in self.pairs)

    def take(self, trees):
        self.pairs.append(self.pair(trees))


def run_rounds(items, trees, share=1.0):
    """Give every item ``share`` of its rounds, all items in turn each round, trees in ABBA."""
    def due(item):
        return item.count < math.ceil(item.rounds * share - 1e-9)
    while any(due(item) for item in items):
        for item in items:
            if due(item):
                item.take(trees if item.count % 2 == 0 else trees[::-1])


def question_items(trees, rounds, folder, cpu):
    """Return (an Item per question, [questions whose answers differ between the trees])."""
    items, differ = [], []
    for q in QUESTIONS:

        def pair(order, q=q):
            return run_together(trees, order, q, folder, cpu)

        # the first run of each: the answers compared; files cached and folders written
        lines = {tree: run_question(exe, q, os.path.join(folder, tree), env, cpu)
                 for tree, (exe, env) in trees.items()}
        if len({tuple(v) for v in lines.values()}) != 1:
            print('%s: the trees print different answers: %r' % (q, lines))
            differ.append(q)
        items.append(Item('whole process', 'dragon_answer ' + q, pair, rounds))
    return items, differ


def run_together(trees, order, question, folder, cpu):
    """
    Run one question in both trees at once on ``cpu``: {tree: (CPU s, wall s)}.

    As ``Workers.time_together``: the scheduler hands the CPU to each every few milliseconds,
    so a slower stretch of the machine hits both alike (in turn, two runs of the same question
    were up to 10 % apart here).  Each one's CPU time is its own (``os.wait4``); its wall time,
    shared with the other, is printed only.
    """
    procs, logs = {}, {}
    for tree in order:
        exe, env = trees[tree]
        logs[tree] = tempfile.TemporaryFile()
        procs[tree] = (time.perf_counter(), subprocess.Popen(
            [str(exe), question, '--out', os.path.join(folder, tree), '--overwrite'], env=env,
            stdin=subprocess.DEVNULL, stdout=logs[tree], stderr=subprocess.STDOUT,
            preexec_fn=on_cpu(cpu)))
    times = {}
    for tree, (started, proc) in procs.items():
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        times[tree] = usage.ru_utime + usage.ru_stime, time.perf_counter() - started
        logs[tree].seek(0)
        output = logs[tree].read().decode(errors='replace')
        logs[tree].close()
        if proc.returncode != 0:
            raise RuntimeError('%s %s exited with %d: %s' % (trees[tree][0], question,
                                                             proc.returncode, output[-2000:]))
    return times


class Worker:
    """One tree's core_workloads.py process, asked one request at a time."""

    def __init__(self, env, cpu):
        self.proc = subprocess.Popen([sys.executable, WORKER], env=env, text=True,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     preexec_fn=on_cpu(cpu))

    def ask(self, **request):
        self.send(**request)
        return self.receive()

    def send(self, **request):
        self.request = request
        self.proc.stdin.write(json.dumps(request) + '\n')
        self.proc.stdin.flush()

    def receive(self):
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError('a core worker ended (its error is above) at %r' % self.request)
        return json.loads(line)

    def close(self):
        if self.proc.poll() is None:
            self.proc.stdin.close()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


class Workers:
    """
    A worker process per tree, renewed between generations (each set up for every workload).

    A process's timings carry its own luck (where its arrays land in memory, its hash seed):
    the same tree measured 2-5 % apart in two long-lived processes, steadily.  Several
    generations of fresh processes, each timing its share of the rounds, let each tree's best
    come from its luckiest process, as the old tree's does.
    """

    def __init__(self, envs, cpu):
        self.envs, self.cpu, self.names, self.by_tree = envs, cpu, [], {}
        self.renew()

    def renew(self):
        self.close()
        self.by_tree = {tree: Worker(env, self.cpu) for tree, env in self.envs.items()}
        for name in self.names:
            self.setup(name, remember=False)

    def setup(self, name, remember=True):
        """Set workload ``name`` up in every worker; return the APIs used ('new / old')."""
        if remember:
            self.names.append(name)
        return ' / '.join(sorted({w.ask(op='setup', name=name)['api']
                                  for w in self.by_tree.values()}))

    def time_together(self, trees, name, repeat, saves=None):
        """
        Time ``name`` in both trees at once on one CPU: {tree: best (CPU s, wall s) of repeat}.

        In turn, the machine's speed drifts between the two (another session's tests, a busier
        host: 10-20 % between two 11 s calls here); at once on one CPU, the scheduler hands it
        to each in turn every few milliseconds, so every slower stretch is shared, and so is
        the cost of the caches each evicts for the other.
        """
        saves = saves or {}
        for tree in trees:
            self.by_tree[tree].send(op='time', name=name, repeat=repeat, save=saves.get(tree))
        answers = {tree: self.by_tree[tree].receive() for tree in trees}
        return {tree: (min(a['cpu']), min(a['wall'])) for tree, a in answers.items()}

    def close(self):
        for worker in self.by_tree.values():
            worker.close()


def check_modules(workers, installs):
    """Return the (tree, package, file) imported from outside the tree's install."""
    wrong = []
    for name, worker in workers.items():
        for package, path in worker.ask(op='modules')['modules'].items():
            if not os.path.realpath(path).startswith(os.path.realpath(installs[name]) + os.sep):
                wrong.append((name, package, path))
    return wrong


def same_results(paths):
    """Whether the saved results of the trees agree: same keys and shapes, within TOLERANCE."""
    first, *others = [np.load(p) for p in paths]
    for other in others:
        if sorted(first.files) != sorted(other.files):
            return False
        for key in first.files:
            a, b = first[key], other[key]
            if a.shape != b.shape or not np.all(np.abs(a - b) <= TOLERANCE):
                return False
    return True


def core_items(workers, folder):
    """Return (an Item per core workload, [workloads whose results differ between the trees])."""
    items, differ = [], []
    for workload in WORKLOADS:
        api = workers.setup(workload)
        # Round 0: one call each, whose results are compared (and which counts as a sample).
        saved = {tree: os.path.join(folder, '%s-%d.npz' % (tree, len(items)))
                 for tree in workers.envs}
        first = workers.time_together(list(saved), workload, 1, saved)
        if not same_results(list(saved.values())):
            differ.append(workload)
        call_s = min(cpu for cpu, _ in first.values())
        repeat = max(1, math.ceil(SAMPLE_S / call_s))
        rounds = min(CORE_ROUNDS, max(2, int(CORE_BUDGET_S / (repeat * call_s))))

        def pair(trees, workload=workload, repeat=repeat):
            return workers.time_together(trees, workload, repeat)

        items.append(Item('core workload', workload, pair, rounds, first, api))
    return items, differ


def time_cores(workers, items, trees):
    """Give the core items their rounds over GENERATIONS of fresh workers."""
    for generation in range(GENERATIONS):
        if generation:
            workers.renew()
        run_rounds(items, trees, (generation + 1) / GENERATIONS)


def report(items):
    """Print the table of new / old; return the items above LIMIT."""
    missed, kind = [], None
    for item in items:
        if item.kind != kind:
            kind = item.kind
            print('%-31s %9s %9s %7s %7s %7s' % (kind, 'new (ms)', 'old (ms)', 'best',
                                                 'wall', 'new/old'))
        ratio = item.ratio()
        if ratio > LIMIT:
            missed.append(item.name)
        print('%-31s %9.2f %9.2f %7.3f %7.3f %7.3f %s  (%d rounds%s)'
              % (item.name, 1e3 * item.best('new'), 1e3 * item.best('old'), item.best_ratio(),
                 item.best_ratio(clock=1), ratio, 'ok' if ratio <= LIMIT else 'SLOWER',
                 item.count, '; ' + item.note if item.note else ''))
    return missed


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--rounds', type=int, default=ROUNDS)
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))   # clean-up runs on SIGTERM too
    sha = baseline_tree.resolve(BASELINE)
    started = time.perf_counter()
    old_install, old_packages = baseline_tree.baseline_install(sha)
    print('old: %s (%s), built or cached in %.1f s; new: this working tree (HEAD %s)'
          % (sha[:7], old_install, time.perf_counter() - started,
             baseline_tree.resolve('HEAD')[:7]), flush=True)
    installs = {'new': baseline_tree.INSTALL, 'old': old_install}
    envs = {'new': baseline_tree.tree_env(installs['new'],
                                          baseline_tree.packages_up_to(baseline_tree.ROOT)),
            'old': baseline_tree.tree_env(old_install, old_packages)}
    workers = None
    with tempfile.TemporaryDirectory(prefix='bench-baseline-') as folder:
        try:
            trees = {name: (baseline_tree.executable(installs[name]), envs[name])
                     for name in installs}
            idle = idle_cpus()
            cpu = next(iter(idle))
            print('every timed process on CPU %d, the idlest of the last second (idle: %s)'
                  % (cpu, ', '.join('CPU %d %.0f %%' % (c, 100 * v) for c, v in idle.items())),
                  flush=True)
            questions, wrong_answers = question_items(trees, args.rounds, folder, cpu)
            run_rounds(questions, list(trees))
            workers = Workers(envs, cpu)
            wrong_modules = check_modules(workers.by_tree, installs)
            cores, wrong_results = core_items(workers, folder)
            time_cores(workers, cores, list(trees))
            # A workload over the limit is measured again as long: a load burst does not
            # repeat itself in the same place, a slower code does.
            for group in (questions, cores):
                for item in group:
                    if item.ratio() > LIMIT:
                        item.rounds *= 2
            run_rounds(questions, list(trees))
            if any(item.count < item.rounds for item in cores):
                time_cores(workers, cores, list(trees))     # in fresh workers again
        finally:
            if workers is not None:
                workers.close()
    items = questions + cores
    print('load average %.1f, %d cores; new, old: the best CPU time of each tree, best their '
          'ratio, wall that of the best wall times; new/old: the median of the round ratios '
          '(the verdict)' % (os.getloadavg()[0], os.cpu_count()))
    missed = report(items)
    for tree, package, path in wrong_modules:
        print('WRONG TREE: the %s worker imported %s from %s' % (tree, package, path))
    if wrong_answers or wrong_results:
        print('DIFFERENT RESULTS: ' + ', '.join(wrong_answers + wrong_results))
    if missed:
        print('SLOWER than %s by more than %.0f %%: %s'
              % (sha[:7], 100 * (LIMIT - 1), ', '.join(missed)))
    return 1 if missed or wrong_answers or wrong_results or wrong_modules else 0


if __name__ == '__main__':
    sys.exit(main())
