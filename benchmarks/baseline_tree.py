"""
A baseline commit built beside the workspace, for ``bench_baseline.py``: cached by its commit.

``baseline_install(sha)`` returns ``build/baseline-<sha>/install``, building it first when it is
not there: a temporary ``git worktree add --detach`` of the commit (removed again, also when the
build fails or is interrupted), then the Makefile's colcon build of the packages
``dragon_answer`` needs (``colcon list --packages-up-to dragon_report``) with the workspace's
venv as the only prefix, and a byte-compile of the result, as ``make setup`` does (the
environment may forbid writing bytecode, and then every run would compile again).  When the
commit's ``src/dragon_msgs`` is the working tree's, the workspace's built interfaces are copied
instead of built again (the CMake build of the messages takes about two minutes; the cores do
not use them).  A build that did not finish leaves no ``built.json``, and is started afresh.

``tree_env(install, packages)`` is the environment of a tree: this process's workspace
environment (scripts/ros_env.sh) with every entry of the workspace's ``install/`` replaced by
the same entry of ``install`` and the packages outside ``packages`` left out, so that both trees
run with the same variables, the same venv and the same lengths of path lists.
"""

import compileall
import contextlib
import json
import os
from pathlib import Path
import shutil
import subprocess
import tempfile

ROOT = Path(__file__).resolve().parents[1]
INSTALL = ROOT / 'install'
VENV = ROOT / '.venv'
#: The executable whose packages are built (and whose questions are timed).
TOP_PACKAGE = 'dragon_report'
MESSAGES = 'dragon_msgs'
#: The variables colcon's setup scripts and the workspace's environment cache set.
PATH_VARIABLES = ('AMENT_PREFIX_PATH', 'CMAKE_PREFIX_PATH', 'COLCON_PREFIX_PATH',
                  'LD_LIBRARY_PATH', 'PYTHONPATH', 'PATH')


def git(*args, cwd=ROOT):
    """Run git in ``cwd``; return its stripped output (a failure raises with git's message)."""
    done = subprocess.run(['git', *args], cwd=cwd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError('git %s: %s' % (' '.join(args), done.stderr.strip()))
    return done.stdout.strip()


def resolve(commit):
    """Return the full sha of ``commit`` (any name git takes)."""
    return git('rev-parse', '--verify', '%s^{commit}' % commit)


def _build_env():
    """Return the Makefile's BUILD_ENV: the venv's wheels as the only CMake / ament prefix."""
    env = dict(os.environ)
    for name in ('AMENT_PREFIX_PATH', 'CMAKE_PREFIX_PATH', 'COLCON_PREFIX_PATH', 'PYTHONPATH',
                 'LD_LIBRARY_PATH'):
        env.pop(name, None)
    env.update(VIRTUAL_ENV=str(VENV), PATH='%s:%s' % (VENV / 'bin', os.environ['PATH']),
               AMENT_PREFIX_PATH=str(VENV), CMAKE_PREFIX_PATH=str(VENV))
    return env


def packages_up_to(tree):
    """Return the packages of ``tree`` that TOP_PACKAGE needs, itself included (colcon)."""
    done = subprocess.run([str(VENV / 'bin' / 'python'), '-m', 'colcon', 'list', '--base-paths',
                           'src', '--packages-up-to', TOP_PACKAGE, '--names-only'], cwd=tree,
                          env=_build_env(), capture_output=True, text=True, check=True)
    return sorted(done.stdout.split())


def same_messages(sha):
    """Whether the working tree's src/dragon_msgs is the commit's (tracked and untracked files)."""
    path = 'src/' + MESSAGES
    changed = subprocess.run(['git', 'diff', '--quiet', sha, '--', path], cwd=ROOT).returncode
    return changed == 0 and not git('ls-files', '--others', '--exclude-standard', path)


@contextlib.contextmanager
def worktree(sha):
    """Yield a temporary detached worktree of ``sha``; removed on the way out, whatever happens."""
    folder = Path(tempfile.mkdtemp(prefix='dragon-baseline-'))
    tree = folder / 'tree'
    try:
        git('worktree', 'add', '--detach', str(tree), sha)
        yield tree
    finally:
        if tree.exists():
            subprocess.run(['git', 'worktree', 'remove', '--force', str(tree)], cwd=ROOT,
                           capture_output=True)
        shutil.rmtree(folder, ignore_errors=True)
        subprocess.run(['git', 'worktree', 'prune'], cwd=ROOT, capture_output=True)


def _colcon_build(tree, cache, skip):
    argv = [str(VENV / 'bin' / 'python'), '-m', 'colcon', '--log-base', str(cache / 'log'),
            'build', '--base-paths', 'src', '--build-base', str(cache / 'build'),
            '--install-base', str(cache / 'install'), '--packages-up-to', TOP_PACKAGE,
            '--event-handlers', 'console_cohesion-', 'status-', 'summary-', 'console_stderr-']
    if skip:
        argv += ['--packages-skip', *skip]
    done = subprocess.run(argv, cwd=tree, env=_build_env(), capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError('colcon build of the baseline failed (%s):\n%s'
                           % (cache / 'log', (done.stdout + done.stderr)[-3000:]))


def baseline_install(sha, say=print):
    """Return (install folder, packages) of commit ``sha``, built first if not cached."""
    cache = ROOT / 'build' / ('baseline-' + sha)
    stamp = cache / 'built.json'
    if stamp.exists():
        return cache / 'install', json.loads(stamp.read_text())['packages']
    shutil.rmtree(cache, ignore_errors=True)
    try:
        with worktree(sha) as tree:
            packages = packages_up_to(tree)
            skip = []
            if MESSAGES in packages and same_messages(sha):
                shutil.copytree(INSTALL / MESSAGES, cache / 'install' / MESSAGES, symlinks=True)
                skip = [MESSAGES]
            say('building %s (%s) into %s%s' % (sha[:7], ', '.join(packages), cache,
                                                ', the interfaces copied' if skip else ''))
            _colcon_build(tree, cache, skip)
        for package in packages:
            site = cache / 'install' / package / 'lib' / 'python3.11' / 'site-packages'
            if site.is_dir():
                compileall.compile_dir(str(site), quiet=2)
        stamp.write_text(json.dumps({'commit': sha, 'packages': packages,
                                     'interfaces': 'copied' if skip else 'built'}))
    except BaseException:
        shutil.rmtree(cache, ignore_errors=True)
        raise
    return cache / 'install', packages


def tree_env(install, packages, base=None):
    """Return the workspace environment with ``install`` for its install tree (module doc)."""
    env = dict(os.environ if base is None else base)
    for name in PATH_VARIABLES:
        if name not in env:
            continue
        entries = []
        for entry in env[name].split(':'):
            try:
                relative = Path(entry).relative_to(INSTALL)
            except ValueError:
                entries.append(entry)           # not the workspace's install tree: kept
                continue
            if not relative.parts:
                entries.append(str(install))    # COLCON_PREFIX_PATH: the install tree itself
            elif relative.parts[0] in packages:
                entries.append(str(install / relative))
        env[name] = ':'.join(entries)
    env.setdefault('PYTHONUNBUFFERED', '1')     # as scripts/ros2_run runs the executables
    return env


def executable(install, name='dragon_answer'):
    """Return the installed ``dragon_report`` executable ``name`` of an install tree."""
    path = install / TOP_PACKAGE / 'lib' / TOP_PACKAGE / name
    if not os.access(path, os.X_OK):
        raise FileNotFoundError('%s is not an executable (make setup?)' % path)
    return path
