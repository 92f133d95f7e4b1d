"""Tests of generate.py's comparison (run by .ci/python-check; needs only the standard library):

    python3 -m unittest discover -s verification -p 'test_generate.py'

The case that made these tests: convergence.csv's energy_change_cutoff at bcc100, a = 2^-2.5 r0,
z = r0, is a relative difference of two sums of about 1e6 terms; one machine's numpy gave
4.683108784104e-10 and another's 4.683110937400e-10 (relative 3e-7, absolute 2.2e-16: the last bit
of the sums).
"""

from __future__ import annotations

import pathlib
import sys
import tempfile
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import generate  # noqa: E402

HEADER = "# generator: test\n"
SCALE = "# check scale: energy_change_cutoff=1 (relative differences)\n"
COLUMNS = "a_over_r0,energy_change_cutoff,energy\n"


def compare(new_rows: list[str], old_rows: list[str], header: str = HEADER + SCALE) -> list[str]:
    with tempfile.TemporaryDirectory() as tmp:
        new, old = pathlib.Path(tmp, "new.csv"), pathlib.Path(tmp, "old.csv")
        new.write_text(header + COLUMNS + "".join(r + "\n" for r in new_rows), encoding="utf-8")
        old.write_text(header + COLUMNS + "".join(r + "\n" for r in old_rows), encoding="utf-8")
        return generate.compare_text_table(new, old, generate.DEFAULT_RTOL)


class DeclaredDifferenceColumns(unittest.TestCase):
    def test_last_bit_change_of_a_difference_passes(self):
        self.assertEqual(
            compare(["1.7e-01,4.683108784104e-10,2.0e-19"], ["1.7e-01,4.683110937400e-10,2.0e-19"]), []
        )

    def test_without_the_declaration_the_same_change_fails(self):
        problems = compare(
            ["1.7e-01,4.683108784104e-10,2.0e-19"], ["1.7e-01,4.683110937400e-10,2.0e-19"], HEADER
        )
        self.assertTrue(any("field 2" in p for p in problems), problems)

    def test_a_real_change_of_a_difference_fails(self):
        # 1e-11 absolute: 1e4 times the last-bit change, 2 % of the value
        problems = compare(["1.7e-01,4.783110937400e-10,2.0e-19"], ["1.7e-01,4.683110937400e-10,2.0e-19"])
        self.assertTrue(any("field 2" in p for p in problems), problems)

    def test_undeclared_columns_keep_the_relative_tolerance(self):
        problems = compare(["1.7e-01,4.0e-10,2.000001e-19"], ["1.7e-01,4.0e-10,2.0e-19"])
        self.assertTrue(any("field 3" in p for p in problems), problems)

    def test_a_declaration_naming_no_column_is_refused(self):
        header = HEADER + "# check scale: energy_chnage_cutoff=1\n"
        problems = compare(["1.7e-01,4.0e-10,2.0e-19"], ["1.7e-01,4.0e-10,2.0e-19"], header)
        self.assertTrue(any("unknown column" in p for p in problems), problems)


if __name__ == "__main__":
    unittest.main()
