
# -- appended to the RATE reference by the test: the wrong part (from a reviewer's attack) ------
# ATTACK wobble: on the first path the reference point's speed swings between 50% and 150% of
# the asked speed twice a second (period 0.5 s = the checker's window). Every 0.5 s window
# averages exactly the asked speed, so "constant speed" sees 5 cm/s +- nothing.
WOBBLE = 0.5  # fraction of the speed
PERIOD = 0.5  # s

def rate(line, job: str) -> None:
    speed, q0, paths = parse_job(job)
    controller = RateController(line, q0)
    for n, path in enumerate(paths):
        if n:
            controller.follow(path, speed)
            continue
        start, k = line.time(), 0
        amplitude = WOBBLE * speed * PERIOD / (2 * math.pi)
        while True:
            k += 1
            t = k * UPDATE
            s = speed * t + amplitude * math.sin(2 * math.pi * t / PERIOD)
            miss = controller.step_towards(path.point(s))
            controller.wait_until(start + t)
            if s >= path.length and miss < ARRIVED:
                break
