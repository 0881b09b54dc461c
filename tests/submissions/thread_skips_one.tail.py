
# -- appended to the THREAD reference by the test: the wrong part --------------------------------
"""Wrong: the second opening is left out (read past), so the third comes out of order."""
_read_job = parse_job


def parse_job(text):
    job = _read_job(text)
    del job["openings"][1]
    return job
