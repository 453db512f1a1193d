"""cograsp.experiments"""
