raise RuntimeError("this submission is broken")
