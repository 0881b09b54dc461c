"""Wrong: closes on the block, waits, and leaves without clearing the stall."""


def grasp(line):
    line.send("A60")
    for _ in range(20):
        line.send("A?")
        line.wait(0.05)
