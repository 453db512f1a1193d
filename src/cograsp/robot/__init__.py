"""cograsp.robot"""
