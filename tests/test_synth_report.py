"""The accuracy report runs and states the acceptance numbers."""
import re

from mocaptutor.synth.report import report


def test_report_tables():
    text = report(seconds=1.1, rate=60)
    assert "| rknee |" in text and "1 mm noise" in text and "| hold |" in text
    worst = re.search(r"Worst RMS .*?noise-free ([\d.]+)°, 1 mm noise ([\d.]+)°", text)
    assert worst and float(worst.group(1)) < 3 and float(worst.group(2)) < 3
    exact = re.findall(r"\| (walk|random) \| \d+ \| ([\d.e+-]+) \| ([\d.e+-]+) \|", text)
    assert len(exact) == 2 and all(float(a) < 1e-6 and float(p) < 1e-9 for _, a, p in exact)
