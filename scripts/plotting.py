"""What plot_run.py and plot_study.py share: their one argument, the result folder, and
matplotlib drawing to files only (the Agg backend: no display needed)."""
import sys


def result_folder(argv, script):
    """DIR of `script DIR`, or None after printing the usage line (the script exits with 2)."""
    if len(argv) != 2:
        print(f"usage: {script} DIR", file=sys.stderr)
        return None
    return argv[1]


def pyplot():
    """matplotlib.pyplot on the Agg backend; raises ImportError when matplotlib is missing."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
