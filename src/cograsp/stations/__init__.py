"""cograsp.stations"""
