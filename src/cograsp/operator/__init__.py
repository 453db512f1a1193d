"""cograsp.operator"""
