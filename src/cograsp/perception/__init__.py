"""cograsp.perception"""
