"""`validate history`: every figure of the kept campaigns and comparisons
against commit (points), printed (output) or plotted (plot); command wires
them to the command line.
"""
