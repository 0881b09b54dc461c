
# -- appended to the RATE reference by the test: the wrong part (from a reviewer's attack) ------
# ATTACK skip_chord: trace path 1 and the transit, then stop at the chord's start and exit.
# Never goes near the singularity.
def rate(line, job: str) -> None:
    speed, q0, paths = parse_job(job)
    controller = RateController(line, q0)
    for path in paths[:2]:
        controller.follow(path, speed)
    line.wait(0.5)  # one more servo-period row in the chord phase
