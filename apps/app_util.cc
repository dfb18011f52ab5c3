int main_stub_app_util;
