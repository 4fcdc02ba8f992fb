// brickray command line: render, bench, info.
int main() { return 0; }
