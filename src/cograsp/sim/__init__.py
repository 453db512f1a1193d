"""cograsp.sim"""
