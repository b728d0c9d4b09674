"""runner.git_commit: the provenance of a run's code; results the runs wrote do not make it dirty."""
import subprocess

from motorde.runner.runner import git_commit


def _git(repo, *args):
    subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True,
                   env={"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
                        "GIT_COMMITTER_EMAIL": "t@t", "HOME": str(repo), "PATH": "/usr/bin:/bin"})


def test_a_changed_results_file_is_not_dirty_code(tmp_path):
    (tmp_path / "results" / "exp1").mkdir(parents=True)
    (tmp_path / "pkg").mkdir()
    (tmp_path / "results" / "exp1" / "runs.csv").write_text("a\n1\n")
    (tmp_path / "pkg" / "code.py").write_text("x = 1\n")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", "-A")
    _git(tmp_path, "commit", "-q", "-m", "c")
    head = git_commit(tmp_path / "pkg")
    assert len(head) == 12 and not head.endswith("+dirty")
    (tmp_path / "results" / "exp1" / "runs.csv").write_text("a\n1\n2\n")  # what a batch writes
    assert git_commit(tmp_path / "pkg") == head
    (tmp_path / "pkg" / "code.py").write_text("x = 2\n")                  # code that computes runs
    assert git_commit(tmp_path / "pkg") == head + "+dirty"


def test_outside_git_it_is_unknown(tmp_path):
    assert git_commit(tmp_path) == "unknown"
